/**
 * Choosing the transport (SPEC §1, §1.1): WebTransport first, WebSocket as the fallback.
 * `fallbackDialer` is pure (the clock is injected): it dials the preferred transport and, when
 * that reports closed before it opened or has not opened within `timeoutMs`, drops it and dials
 * the fallback on the same sink; once the preferred one failed, later reconnects go straight to
 * the fallback. `transportChoice` reads `?transport=ws|wt` (forces one).
 */

import type { Dialer, Transport, TransportSink } from './transport';

/** Which transport to use: `auto` tries WebTransport first. */
export type TransportChoice = 'auto' | 'ws' | 'wt';

/** `?transport=ws|wt` of a query string; anything else is `auto`. */
export function transportChoice(search: string): TransportChoice {
  const m = /(?:^|[?&])transport=(ws|wt)(?:&|$)/.exec(search);
  return m?.[1] === 'ws' || m?.[1] === 'wt' ? m[1] : 'auto';
}

/** How long WebTransport may take to open before the WebSocket is tried, ms. */
export const FALLBACK_AFTER_MS = 1500;

/** A transport that names its kind (`ws`/`wt`) and its acknowledgement interval. */
export interface KindedTransport extends Transport {
  readonly kind: string;
  readonly ackIntervalSnapshots?: number | undefined;
}

/** A timer: `after(ms, f)` returns a cancel function. */
export type After = (ms: number, f: () => void) => () => void;

/** A dialer that tries `preferred` and falls back to `fallback` (see the file's comment). */
export function fallbackDialer(
  preferred: (sink: TransportSink) => KindedTransport,
  fallback: (sink: TransportSink) => KindedTransport,
  after: After,
  timeoutMs = FALLBACK_AFTER_MS,
): Dialer & { failedOver: () => boolean } {
  let failedOver = false;
  const dial = (sink: TransportSink): KindedTransport => {
    if (failedOver) return fallback(sink);
    // The transport the session holds: forwards to whichever is current.
    let current: KindedTransport | null = null;
    let opened = false;
    let switched = false;
    const toFallback = (): void => {
      if (switched || opened) return;
      switched = true;
      failedOver = true;
      cancel();
      const old = current;
      current = fallback(sink);
      old?.close();
    };
    const inner: TransportSink = {
      opened: () => {
        if (switched) return;
        opened = true;
        cancel();
        sink.opened();
      },
      received: (b) => {
        if (!switched) sink.received(b);
      },
      closed: (reason) => {
        if (switched) return;
        if (!opened) toFallback();
        else sink.closed(reason);
      },
    };
    const cancel = after(timeoutMs, toFallback);
    current = preferred(inner);
    return {
      get kind() {
        return current?.kind ?? '';
      },
      get ackIntervalSnapshots() {
        return current?.ackIntervalSnapshots;
      },
      send: (b) => current?.send(b),
      close: () => {
        cancel();
        switched = true;
        current?.close();
      },
    };
  };
  return Object.assign(dial, { failedOver: () => failedOver });
}
