/**
 * Held frames: the drawn frames at which the remote entities' display tick is past the newest
 * snapshot table, so there is nothing to interpolate to and they are extrapolated from their
 * references (or held). The bots count the same figure against the same render delay
 * (kappa-bot `feel.rs`); the debug hook (`heldFrames`) shows this one to browser tests.
 */

/** Calls closer together than this are one frame (the own-ship lookups between frames), ms. */
export const SAME_FRAME_MS = 4;

/** Frames counted and the held ones among them. */
export interface HeldCount {
  readonly frames: number;
  readonly held: number;
}

export class HeldFrames implements HeldCount {
  frames = 0;
  held = 0;
  private lastMs = Number.NEGATIVE_INFINITY;

  /** A frame at `nowMs` drawn at `displayTick` with the newest table at `newestTick` (not counted before both exist). */
  frame(nowMs: number, displayTick: number, newestTick: number): void {
    if (!Number.isFinite(displayTick) || !Number.isFinite(newestTick)) return;
    if (nowMs - this.lastMs < SAME_FRAME_MS) return;
    this.lastMs = nowMs;
    this.frames++;
    if (newestTick < displayTick) this.held++;
  }
}
