/**
 * Complex numbers: `{ re, im }` values (`Complex` to read, `MutComplex` for caller-owned outputs)
 * and a few operations with a fixed operation order (each written out in real arithmetic, no
 * `Math.hypot`, no fused tricks), as the Rust kernel's (`server/kappa-geom/src/complex.rs`).
 *
 * The kernel's hot paths (products, reduction loops) do not call these helpers; they work on
 * scalar locals and write caller-owned records (`isometry.ts`).
 */

/** A complex number `re + i·im`; also a chart point. Example: `{ re: 0.3, im: 0.2 }`. */
export interface Complex {
  readonly re: number;
  readonly im: number;
}

/** A caller-owned complex output (the `*Into` functions write it); readable as a `Complex`. */
export interface MutComplex {
  re: number;
  im: number;
}

/** `re + i·im`. */
export function complex(re: number, im = 0): Complex {
  return { re, im };
}

export const ZERO: Complex = complex(0, 0);
export const ONE: Complex = complex(1, 0);
export const I: Complex = complex(0, 1);

export function add(a: Complex, b: Complex): Complex {
  return { re: a.re + b.re, im: a.im + b.im };
}

export function sub(a: Complex, b: Complex): Complex {
  return { re: a.re - b.re, im: a.im - b.im };
}

/** `(a.re·b.re − a.im·b.im) + i(a.re·b.im + a.im·b.re)`. */
export function mul(a: Complex, b: Complex): Complex {
  return { re: a.re * b.re - a.im * b.im, im: a.re * b.im + a.im * b.re };
}

/** `a·b̄`. */
export function mulConj(a: Complex, b: Complex): Complex {
  return { re: a.re * b.re + a.im * b.im, im: a.im * b.re - a.re * b.im };
}

/**
 * `a/b = a·b̄/|b|²` (the textbook formula, as num-complex does it). Division by 0 gives NaN
 * parts, not ∞: callers that can meet the point at infinity (κ > 0) use homogeneous forms.
 */
export function div(a: Complex, b: Complex): Complex {
  const d = b.re * b.re + b.im * b.im;
  return { re: (a.re * b.re + a.im * b.im) / d, im: (a.im * b.re - a.re * b.im) / d };
}

export function conj(a: Complex): Complex {
  return { re: a.re, im: -a.im };
}

export function neg(a: Complex): Complex {
  return { re: -a.re, im: -a.im };
}

/** `s·a` for real s. */
export function scale(a: Complex, s: number): Complex {
  return { re: a.re * s, im: a.im * s };
}

/** `|a|²`. */
export function abs2(a: Complex): number {
  return a.re * a.re + a.im * a.im;
}

/** `|a| = √(re² + im²)`. */
export function abs(a: Complex): number {
  return Math.sqrt(a.re * a.re + a.im * a.im);
}

/** `arg a ∈ [−π, π]` (atan2). */
export function arg(a: Complex): number {
  return Math.atan2(a.im, a.re);
}

/** `e^{iθ}`. */
export function expi(theta: number): Complex {
  return { re: Math.cos(theta), im: Math.sin(theta) };
}

/** `Re(ā·b) = a.re·b.re + a.im·b.im`. */
export function dot(a: Complex, b: Complex): number {
  return a.re * b.re + a.im * b.im;
}

export function isFiniteComplex(a: Complex): boolean {
  return Number.isFinite(a.re) && Number.isFinite(a.im);
}
