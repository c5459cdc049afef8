/**
 * The WebTransport edge of the network layer (SPEC §1.1): `WebTransportTransport` asks the
 * server where WebTransport listens (`GET /api/transport`: the UDP port and, for a self-signed
 * certificate, the SHA-256 to pin with `serverCertificateHashes`), opens the session and one
 * bidirectional stream, and then moves bytes: the `Join` in a frame on the stream, every later
 * message as a datagram; the server's frames and datagrams go to the sink alike. No rules here.
 */

import { DATAGRAM_ACK_INTERVAL_SNAPSHOTS, MAX_SERVER_MESSAGE_BYTES, MSG_JOIN } from 'kappa-proto';
import type { Role } from 'kappa-proto';
import { FrameReader, frame } from './frames';
import type { Transport, TransportSink } from './transport';

/** What `GET /api/transport` says of WebTransport. */
export interface WtInfo {
  readonly port: number;
  readonly path: string;
  readonly certificateHashes: readonly string[];
}

/** Whether this browser has WebTransport at all. */
export function webTransportAvailable(): boolean {
  return typeof (globalThis as { WebTransport?: unknown }).WebTransport === 'function';
}

function hexBytes(hex: string): Uint8Array<ArrayBuffer> {
  const out = new Uint8Array(hex.length / 2);
  for (let i = 0; i < out.length; i++) out[i] = parseInt(hex.slice(2 * i, 2 * i + 2), 16);
  return out;
}

function isWtInfo(x: unknown): x is WtInfo {
  const o = x as Partial<WtInfo> | null;
  return typeof o === 'object' && o !== null && typeof o.port === 'number' && typeof o.path === 'string' && Array.isArray(o.certificateHashes);
}

/** The WebTransport session URL of a match page URL (`/ws/ID`, `http(s)://host/ws/ID`). */
export function sessionUrl(matchUrl: string, info: WtInfo, role: Role, name: string, base?: string): string {
  const u = new URL(matchUrl, base ?? globalThis.location?.href);
  const id = u.pathname.split('/').filter((s) => s !== '').pop() ?? '';
  const out = new URL(`https://${u.hostname.includes(':') ? `[${u.hostname}]` : u.hostname}:${info.port}${info.path}/${encodeURIComponent(id)}`);
  out.searchParams.set('role', role);
  out.searchParams.set('name', name);
  return out.toString();
}

/** A WebTransport session to the server, reporting to one `TransportSink`. */
export class WebTransportTransport implements Transport {
  readonly kind = 'wt';
  /** Deltas over datagrams need an acknowledged baseline (SPEC §4.2). */
  readonly ackIntervalSnapshots = DATAGRAM_ACK_INTERVAL_SNAPSHOTS;
  private wt: WebTransport | null = null;
  private stream: WritableStreamDefaultWriter<Uint8Array> | null = null;
  private datagrams: WritableStreamDefaultWriter<Uint8Array> | null = null;
  private done = false;

  constructor(matchUrl: string, role: Role, name: string, private readonly sink: TransportSink) {
    void this.open(matchUrl, role, name);
  }

  private end(reason: string): void {
    if (this.done) return;
    this.done = true;
    this.sink.closed(reason);
    this.close();
  }

  private async open(matchUrl: string, role: Role, name: string): Promise<void> {
    try {
      const page = new URL(matchUrl, globalThis.location?.href);
      const origin = `${page.protocol === 'wss:' ? 'https:' : page.protocol === 'ws:' ? 'http:' : page.protocol}//${page.host}`;
      const res = await fetch(`${origin}/api/transport`);
      const body = (await res.json()) as { webtransport?: unknown };
      if (!isWtInfo(body.webtransport)) {
        this.end('the server offers no WebTransport');
        return;
      }
      const info = body.webtransport;
      const options: WebTransportOptions = {};
      if (info.certificateHashes.length > 0) {
        options.serverCertificateHashes = info.certificateHashes.map((h) => ({ algorithm: 'sha-256', value: hexBytes(h) }));
      }
      if (this.done) return;
      const wt = new WebTransport(sessionUrl(matchUrl, info, role, name), options);
      this.wt = wt;
      wt.closed.then(
        () => this.end('WebTransport closed'),
        () => this.end('WebTransport failed'),
      );
      await wt.ready;
      const bidi = await wt.createBidirectionalStream();
      if (this.done) return;
      this.stream = bidi.writable.getWriter();
      this.datagrams = wt.datagrams.writable.getWriter();
      void this.readStream(bidi.readable.getReader());
      void this.readDatagrams(wt.datagrams.readable.getReader());
      this.sink.opened();
    } catch (e: unknown) {
      this.end(`WebTransport: ${String(e)}`);
    }
  }

  private async readStream(r: ReadableStreamDefaultReader<Uint8Array>): Promise<void> {
    const frames = new FrameReader(MAX_SERVER_MESSAGE_BYTES);
    try {
      for (;;) {
        const { value, done } = await r.read();
        if (done) break;
        for (const m of frames.push(value)) if (!this.done) this.sink.received(m);
      }
      this.end('stream ended');
    } catch (e: unknown) {
      this.end(`stream: ${String(e)}`);
    }
  }

  private async readDatagrams(r: ReadableStreamDefaultReader<Uint8Array>): Promise<void> {
    try {
      for (;;) {
        const { value, done } = await r.read();
        if (done) return;
        if (!this.done) this.sink.received(value);
      }
    } catch {
      // The session's `closed` reports the end.
    }
  }

  send(bytes: Uint8Array): void {
    if (this.done) return;
    // The Join must arrive (and first): on the stream. Inputs, acks and pings: datagrams.
    const w = bytes[0] === MSG_JOIN ? this.stream : this.datagrams;
    const msg = bytes[0] === MSG_JOIN ? frame(bytes) : bytes;
    w?.write(msg).catch(() => undefined);
  }

  close(): void {
    this.done = true;
    try {
      this.wt?.close({ closeCode: 0, reason: 'bye' });
    } catch {
      // Already closed.
    }
    this.wt = null;
  }
}
