/**
 * References (SPEC §4.2): the quantized state of one entity at its anchor tick, the mirror of
 * `kappa_net::Reference`. Its own module so that prediction (`predict.ts`, which reads
 * references) and the tables (`table.ts`, which predict residuals) both import it and not each
 * other: the arrow runs `reference ← predict ← table`.
 */

import type { QuantizedPose } from 'kappa-proto';

/** Kind and kind-specific fields of a reference. */
export type RefBody =
  | {
      readonly kind: 'ship';
      /** Owner's slot, 0..15. */
      readonly slot: number;
      /** Bit 0 invulnerable. */
      readonly flags: number;
      /** Buttons held from the anchor on. */
      readonly buttons: number;
      /** Body velocity / VEL_STEP, i16. */
      readonly ux: number;
      readonly uy: number;
    }
  | {
      readonly kind: 'rock';
      /** 0 small, 1 medium, 2 large. */
      readonly size: number;
      /** Speed / VEL_STEP, 0..16383. */
      readonly speed: number;
    }
  | {
      readonly kind: 'bullet';
      /** Shooter's slot. */
      readonly owner: number;
      readonly speed: number;
    };

/** The quantized state of one entity at its anchor tick. */
export interface Reference {
  /** The (snapshot) tick the state is for. Example: 1234. */
  readonly anchor: number;
  readonly pose: QuantizedPose;
  readonly body: RefBody;
}
