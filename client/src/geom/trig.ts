/**
 * κ-trigonometry (GEOMETRY.md §1): `sin_κ x = sin(√κ x)/√κ`, `cos_κ x = cos(√κ x)`,
 * `tan_κ = sin_κ/cos_κ` for κ > 0; `x, 1, x` for κ = 0; the hyperbolic versions for κ < 0; and
 * their inverses. Identities: `cos_κ² + κ sin_κ² = 1`, `tan_κ' = 1 + κ tan_κ²`.
 *
 * Below `|κx²| < SERIES_THRESHOLD` the power series are used (they are exact to far below one
 * ulp there): the functions are then smooth and free of 0/0 as κ → 0.
 */

/** `|κx²|` below which the series are used. At 1e-4 the first omitted term is ≤ 3e-18 relative. */
export const SERIES_THRESHOLD = 1e-4;

/** `tan_κ x = x + κx³/3 + 2κ²x⁵/15 + 17κ³x⁷/315 + …` for small `κx²`. */
export function tanK(kappa: number, x: number): number {
  const u = kappa * x * x;
  if (Math.abs(u) < SERIES_THRESHOLD) {
    return x * (1 + u * (1 / 3 + u * (2 / 15 + u * (17 / 315))));
  }
  if (kappa > 0) {
    const r = Math.sqrt(kappa);
    return Math.tan(r * x) / r;
  }
  const r = Math.sqrt(-kappa);
  return Math.tanh(r * x) / r;
}

/** `sin_κ x = x − κx³/6 + κ²x⁵/120 − …` for small `κx²`. */
export function sinK(kappa: number, x: number): number {
  const u = kappa * x * x;
  if (Math.abs(u) < SERIES_THRESHOLD) {
    return x * (1 - u * (1 / 6 - u * (1 / 120 - u * (1 / 5040))));
  }
  if (kappa > 0) {
    const r = Math.sqrt(kappa);
    return Math.sin(r * x) / r;
  }
  const r = Math.sqrt(-kappa);
  return Math.sinh(r * x) / r;
}

/** `cos_κ x = 1 − κx²/2 + κ²x⁴/24 − …` for small `κx²`. */
export function cosK(kappa: number, x: number): number {
  const u = kappa * x * x;
  if (Math.abs(u) < SERIES_THRESHOLD) {
    return 1 - u * (1 / 2 - u * (1 / 24 - u * (1 / 720)));
  }
  return kappa > 0 ? Math.cos(Math.sqrt(kappa) * x) : Math.cosh(Math.sqrt(-kappa) * x);
}

/**
 * `arctan_κ y = Σ (−κ)ⁿ y^{2n+1}/(2n+1)` (the corrected sign of the seed paper's eq 5) for small
 * `κy²`; `atan(√κ y)/√κ` or `artanh(√−κ y)/√−κ` otherwise (κ < 0: finite for `|y| < 1/√−κ`).
 */
export function arctanK(kappa: number, y: number): number {
  const u = kappa * y * y;
  if (Math.abs(u) < SERIES_THRESHOLD) {
    return y * (1 - u * (1 / 3 - u * (1 / 5 - u * (1 / 7 - u * (1 / 9)))));
  }
  if (kappa > 0) {
    const r = Math.sqrt(kappa);
    return Math.atan(r * y) / r;
  }
  const r = Math.sqrt(-kappa);
  return Math.atanh(r * y) / r;
}

/**
 * `arcsin_κ y = y + κy³/6 + 3κ²y⁵/40 + 5κ³y⁷/112 + …` for small `κy²`; `asin(√κ y)/√κ` (the
 * argument clamped to [−1, 1] against rounding) or `asinh(√−κ y)/√−κ` otherwise.
 */
export function arcsinK(kappa: number, y: number): number {
  const u = kappa * y * y;
  if (Math.abs(u) < SERIES_THRESHOLD) {
    return y * (1 + u * (1 / 6 + u * (3 / 40 + u * (5 / 112))));
  }
  if (kappa > 0) {
    const r = Math.sqrt(kappa);
    return Math.asin(Math.min(1, Math.max(-1, r * y))) / r;
  }
  const r = Math.sqrt(-kappa);
  return Math.asinh(r * y) / r;
}
