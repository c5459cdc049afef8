/**
 * Float assertions for the kernel tests, in the manner of glam's `assert_approx_eq!`: an explicit
 * tolerance, and a failure message that prints both values, the bound and the real difference.
 * Plain functions that throw, so that fast-check properties can use them too.
 */

import type { Complex } from './complex';
import { type Isometry, isometryGap } from './isometry';

/** The curvatures every κ-generic test runs for (GEOMETRY.md's verification set). */
export const TEST_KAPPAS = [-1, 0, 1, 0.37, -2.5] as const;

function fail(what: string, got: string, want: string, diff: number, bound: number): never {
  throw new Error(
    `${what}: got ${got}, want ${want}; |diff| = ${diff.toExponential(3)} > bound ${bound.toExponential(3)}`,
  );
}

/** `|got − want| ≤ eps·max(1, |want|)` (relative above 1, absolute below). */
export function assertClose(got: number, want: number, eps: number, what = 'value'): void {
  const d = Math.abs(got - want);
  const bound = eps * Math.max(1, Math.abs(want));
  if (!(d <= bound)) {
    fail(what, String(got), String(want), d, bound);
  }
}

/** `|got − want| ≤ eps·|want|` (purely relative; for golden values). */
export function assertRel(got: number, want: number, eps: number, what = 'value'): void {
  const d = Math.abs(got - want);
  const bound = eps * Math.abs(want);
  if (!(d <= bound)) {
    fail(what, String(got), String(want), d, bound);
  }
}

function showC(z: Complex): string {
  return `${z.re}${z.im < 0 || Object.is(z.im, -0) ? '-' : '+'}${Math.abs(z.im)}i`;
}

/** `|got − want| ≤ eps·max(1, |want|)` for complex numbers as a whole. */
export function assertCloseC(got: Complex, want: Complex, eps: number, what = 'value'): void {
  const d = Math.hypot(got.re - want.re, got.im - want.im);
  const bound = eps * Math.max(1, Math.hypot(want.re, want.im));
  if (!(d <= bound)) {
    fail(what, showC(got), showC(want), d, bound);
  }
}

/** `|got − want| ≤ eps·|want|` for complex numbers (golden values). */
export function assertRelC(got: Complex, want: Complex, eps: number, what = 'value'): void {
  const d = Math.hypot(got.re - want.re, got.im - want.im);
  const bound = eps * Math.hypot(want.re, want.im);
  if (!(d <= bound)) {
    fail(what, showC(got), showC(want), d, bound);
  }
}

function showG(g: Isometry): string {
  return `(α ${showC(g.alpha)}, β ${showC(g.beta)}, ε ${g.parity})`;
}

/** The two isometries are the same map (up to ±) within `eps·max(1, |α| + |β|)`. */
export function assertSameIsometry(got: Isometry, want: Isometry, eps: number, what = 'isometry'): void {
  const d = isometryGap(got, want);
  const scale = Math.hypot(want.alpha.re, want.alpha.im) + Math.hypot(want.beta.re, want.beta.im);
  const bound = eps * Math.max(1, scale);
  if (!(d <= bound)) {
    fail(what, showG(got), showG(want), d, bound);
  }
}

/** `cond`, else an error naming `what`. */
export function assertTrue(cond: boolean, what: string): void {
  if (!cond) {
    throw new Error(what);
  }
}
