/**
 * The session's view of a connection (SPEC §1): a `Transport` to send bytes and close, a
 * `TransportSink` the transport reports to, and a `Dialer` that opens one per attempt. The
 * WebSocket edge (`ws.ts`), the WebTransport edge (`wt.ts`), the fallback between them
 * (`dial.ts`) and the tests' fake server implement them; `session.ts` only uses them.
 */

/** Sends bytes to the server; `close` ends the connection (no callbacks needed after it). */
export interface Transport {
  send(bytes: Uint8Array): void;
  close(): void;
  /** `ws` or `wt` (shown in the HUD); absent: unnamed (tests). */
  readonly kind?: string;
  /** Acknowledge one snapshot in this many (default `ACK_INTERVAL_SNAPSHOTS`; datagrams: 1). */
  readonly ackIntervalSnapshots?: number | undefined;
}

/** What a transport reports, for one connection attempt. */
export interface TransportSink {
  /** The connection is open. */
  opened(): void;
  /** One binary message from the server. */
  received(bytes: Uint8Array): void;
  /** The connection is gone (or never opened). */
  closed(reason: string): void;
}

/** Opens a connection that reports to `sink` (called again for every reconnect). */
export type Dialer = (sink: TransportSink) => Transport;
