/**
 * Snapshot gaps: the time between complete snapshot tables arriving at this client, the figure
 * a player feels as freezes (kappa-bot `feel.rs` measures the same at the bots, with the same
 * nearest-rank quantiles). `connect` (ws.ts) feeds it every table the session completes; the
 * debug hook (`snapshotGaps`) shows it to browser tests and the link bench's Chromium player,
 * which read it over a window: `summary(from)` counts only the gaps after the first `from`.
 */

/** Gaps kept (at 20 snapshots/s, about 14 hours); later ones are dropped, and counted. */
export const MAX_GAPS = 1_000_000;

/** Gaps over a window, ms (null quantiles when it has none). */
export interface GapSummary {
  /** Gaps in the window. */
  readonly count: number;
  readonly p50: number | null;
  readonly p99: number | null;
  readonly max: number | null;
}

/** p-quantile of sorted values by nearest rank (the bots' `quantile`), null when empty. */
export function quantile(sorted: readonly number[], q: number): number | null {
  if (sorted.length === 0) return null;
  const i = Math.round((sorted.length - 1) * Math.min(1, Math.max(0, q)));
  return sorted[i] ?? null;
}

export class SnapshotGaps {
  private readonly gaps: number[] = [];
  private lastMs = Number.NaN;
  /** Gaps not kept (past `MAX_GAPS`). */
  dropped = 0;

  /** Gaps recorded so far (a window's `from`). */
  get count(): number {
    return this.gaps.length;
  }

  /** A complete table arrived at `nowMs` (the first one only starts the clock). */
  arrived(nowMs: number): void {
    if (!Number.isFinite(nowMs)) return;
    const last = this.lastMs;
    this.lastMs = nowMs;
    if (Number.isNaN(last)) return;
    if (this.gaps.length >= MAX_GAPS) {
      this.dropped++;
      return;
    }
    this.gaps.push(Math.max(0, nowMs - last));
  }

  /** The gaps after the first `from` (default all): count, p50, p99, max. */
  summary(from = 0): GapSummary {
    const w = this.gaps.slice(Math.max(0, Math.floor(from))).sort((a, b) => a - b);
    return { count: w.length, p50: quantile(w, 0.5), p99: quantile(w, 0.99), max: w.length === 0 ? null : (w[w.length - 1] ?? null) };
  }
}
