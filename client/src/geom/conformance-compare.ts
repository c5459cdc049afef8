/**
 * The comparison rules of the conformance contract's vector file:
 * - numbers, and each `[x, y]` complex number as a whole: `|got − want| ≤ tol·max(1, |want|)`;
 * - `theta`: the same after wrapping `got − want` into (−π, π];
 * - `parity`, `exterior` (and any other non-number): equal;
 * - an expected `error`: the answer must be an error too (any text); an unexpected one fails.
 */

import type { Json, JsonObject } from './conformance-core';
import { wrapAngle } from './pose';

function isObject(v: Json): v is JsonObject {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

function isPair(v: Json): v is readonly [number, number] {
  return Array.isArray(v) && v.length === 2 && typeof v[0] === 'number' && typeof v[1] === 'number';
}

function show(v: Json): string {
  return JSON.stringify(v);
}

/** Keys compared exactly even though they hold numbers. */
const EXACT_KEYS: ReadonlySet<string> = new Set(['parity']);

function compareAt(got: Json, want: Json, tol: number, path: string, key: string | null, out: string[]): void {
  if (isObject(want)) {
    if (!isObject(got)) {
      out.push(`${path}: expected an object, got ${show(got)}`);
      return;
    }
    if ('error' in want) {
      if (!('error' in got)) {
        out.push(`${path}: expected an error, got ${show(got)}`);
      }
      return;
    }
    if ('error' in got) {
      out.push(`${path}: unexpected error ${show(got['error'] ?? null)}`);
      return;
    }
    const gk = Object.keys(got).sort();
    const wk = Object.keys(want).sort();
    if (gk.join(',') !== wk.join(',')) {
      out.push(`${path}: keys differ: got [${gk.join(', ')}], want [${wk.join(', ')}]`);
      return;
    }
    for (const k of wk) {
      compareAt(got[k] ?? null, want[k] ?? null, tol, `${path}.${k}`, k, out);
    }
    return;
  }
  if (isPair(want)) {
    if (!isPair(got)) {
      out.push(`${path}: expected an [x, y] pair, got ${show(got)}`);
      return;
    }
    const d = Math.hypot(got[0] - want[0], got[1] - want[1]);
    const bound = tol * Math.max(1, Math.hypot(want[0], want[1]));
    if (!(d <= bound)) {
      out.push(`${path}: got ${show(got)}, want ${show(want)}, |diff| ${d.toExponential(3)} > ${bound.toExponential(3)}`);
    }
    return;
  }
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) {
      out.push(`${path}: got ${show(got)}, want ${show(want)}`);
      return;
    }
    want.forEach((w, i) => compareAt(got[i] ?? null, w, tol, `${path}[${i}]`, null, out));
    return;
  }
  if (typeof want === 'number' && (key === null || !EXACT_KEYS.has(key))) {
    if (typeof got !== 'number') {
      out.push(`${path}: expected a number, got ${show(got)}`);
      return;
    }
    const d = key === 'theta' ? Math.abs(wrapAngle(got - want)) : Math.abs(got - want);
    const bound = tol * Math.max(1, Math.abs(want));
    if (!(d <= bound)) {
      const what = key === 'theta' ? '|diff mod 2π|' : '|diff|';
      out.push(`${path}: got ${got}, want ${want}, ${what} ${d.toExponential(3)} > ${bound.toExponential(3)}`);
    }
    return;
  }
  if (got !== want) {
    out.push(`${path}: got ${show(got)}, want ${show(want)}`);
  }
}

/** The differences between an answer and the expected one (empty when they agree). */
export function compareAnswers(got: Json, want: Json, tol: number): string[] {
  const out: string[] = [];
  compareAt(got, want, tol, 'answer', null, out);
  return out;
}
