/**
 * How far behind the arrival clock (`Session.arrivalTime`) a view draws remote entities by default (`NetMatchView`'s
 * `delayTicks` when none is given): the one formula, beside the constants it reads.
 */

import { MAX_RENDER_DELAY_MS, RENDER_DELAY_INTERVALS, SPECTATOR_BATCH } from 'kappa-proto';
import type { Role } from 'kappa-proto';

/**
 * The default remote delay, ticks: `RENDER_DELAY_INTERVALS` snapshot intervals, at most
 * `MAX_RENDER_DELAY_MS` (both from kappa-proto's constants, which the bots' held-frame figure
 * reads too: kappa-bot `feel.rs` `render_delay_ticks`, the same formula); a spectator's
 * `SPECTATOR_BATCH − 1` intervals more, as its snapshots come in batches, the first of a batch
 * that much late (SPEC §4.2).
 */
export function defaultDelayTicks(role: Role, interval: number, tickMs: number): number {
  const player = Math.min(RENDER_DELAY_INTERVALS * interval, MAX_RENDER_DELAY_MS / tickMs);
  return role === 'spectator' ? player + (SPECTATOR_BATCH - 1) * interval : player;
}
