/**
 * The kernel's one error type. Kernel functions check no preconditions on the hot path (they are
 * documented instead); they throw only for conditions that the caller cannot cheaply rule out.
 */

/** Why a kernel call failed. */
export const GEOM_ERROR_KINDS = [
  /** A reduction needed more than `MAX_REDUCE_STEPS` side crossings. */
  'reduce-steps',
  /** A chart point so far out that |z|² overflows (|z| > 1.3e154, κ ≥ 0): it cannot be reduced. */
  'overflow',
  /** No lift of P₁ has the parity of P₀ (interpolation between poses of different bodies). */
  'parity-mismatch',
] as const;

export type GeomErrorKind = (typeof GEOM_ERROR_KINDS)[number];

export class GeomError extends Error {
  readonly kind: GeomErrorKind;

  constructor(kind: GeomErrorKind, message: string) {
    super(message);
    this.name = 'GeomError';
    this.kind = kind;
  }
}
