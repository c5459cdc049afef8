/**
 * The browser edge of the network layer: a WebSocket `Transport` (binary frames as
 * ArrayBuffers) and `connect`, which wires a `Session` and a `NetMatchView` to it and drives the
 * session's timers (and feeds the snapshot-gap counter, gaps.ts). Every rule lives in the pure modules; this file only moves bytes and time.
 */

import { fromHex } from 'kappa-proto';
import type { Role } from 'kappa-proto';
import { NetMatchView } from './match-view';
import type { MatchViewOptions } from './match-view';
import { describeProblem } from './problem';
import { SnapshotGaps } from './gaps';
import { Session } from './session';
import type { SessionOptions } from './session';
import type { Dialer, Transport, TransportSink } from './transport';
import { fallbackDialer, transportChoice } from './dial';
import type { TransportChoice } from './dial';
import { WebTransportTransport, webTransportAvailable } from './wt';
import type { MatchView } from './view';

/** How often the session's timers run, ms (inputs are per 16.7 ms tick). */
export const UPDATE_INTERVAL_MS = 4;

/** A WebSocket to the server, reporting to one `TransportSink`. */
export class WebSocketTransport implements Transport {
  readonly kind = 'ws';
  private readonly ws: WebSocket;

  constructor(url: string, sink: TransportSink) {
    const ws = new WebSocket(url);
    ws.binaryType = 'arraybuffer';
    let closed = false;
    const close = (reason: string): void => {
      if (closed) return;
      closed = true;
      sink.closed(reason);
    };
    ws.onopen = () => sink.opened();
    ws.onmessage = (ev: MessageEvent<unknown>) => {
      if (ev.data instanceof ArrayBuffer) {
        sink.received(new Uint8Array(ev.data));
      } else {
        // SPEC §1: one message per binary frame; a text frame is a broken server.
        ws.close(1003, 'text frame');
        close('text frame from the server');
      }
    };
    ws.onerror = () => close('connection error');
    ws.onclose = (ev: CloseEvent) => close(`closed (${ev.code}${ev.reason === '' ? '' : ` ${ev.reason}`})`);
    this.ws = ws;
  }

  send(bytes: Uint8Array): void {
    if (this.ws.readyState === WebSocket.OPEN) {
      this.ws.send(bytes);
    }
  }

  close(): void {
    this.ws.onopen = null;
    this.ws.onmessage = null;
    this.ws.onerror = null;
    this.ws.onclose = null;
    if (this.ws.readyState === WebSocket.CONNECTING || this.ws.readyState === WebSocket.OPEN) {
      this.ws.close(1000, 'bye');
    }
  }
}

/**
 * The socket URL of a match: `url` is `ws(s)://host/ws/{match_id}` or `/ws/{match_id}` or an
 * http(s) URL (mapped to ws(s)); role and name are added as query parameters (SPEC §2).
 */
export function matchSocketUrl(url: string, role: Role, name: string, base?: string): string {
  const u = new URL(url, base ?? globalThis.location?.href);
  if (u.protocol === 'http:') u.protocol = 'ws:';
  if (u.protocol === 'https:') u.protocol = 'wss:';
  u.searchParams.set('role', role);
  u.searchParams.set('name', name);
  return u.toString();
}

/**
 * The dialer for `choice`: `ws` the WebSocket alone, `wt` WebTransport alone, `auto`
 * WebTransport first with the WebSocket as the fallback (or the WebSocket alone in a browser
 * without WebTransport).
 */
export function chooseDialer(choice: TransportChoice, url: string, socketUrl: string, role: Role, name: string): Dialer {
  const ws = (sink: TransportSink): WebSocketTransport => new WebSocketTransport(socketUrl, sink);
  const wt = (sink: TransportSink): WebTransportTransport => new WebTransportTransport(url, role, name, sink);
  if (choice === 'ws' || (choice === 'auto' && !webTransportAvailable())) return ws;
  if (choice === 'wt') return wt;
  const after = (ms: number, f: () => void): (() => void) => {
    const t = setTimeout(f, ms);
    return () => clearTimeout(t);
  };
  return fallbackDialer(wt, ws, after);
}

/** A connected match: the view for the renderer and the controls for the UI. */
export interface NetClient {
  readonly session: Session;
  readonly view: NetMatchView;
  /** The gaps between complete snapshot tables arriving (gaps.ts), for the debug hook. */
  readonly gaps: SnapshotGaps;
  /** Resolves at the first Welcome; rejects if the session closes before one. */
  readonly ready: Promise<MatchView>;
  /** The buttons held from now on (bits: 0 left, 1 right, 2 thrust, 3 fire). */
  setButtons(bits: number): void;
  /** A short press that counts for the next tick even if released before it. */
  press(bits: number): void;
  /** Leave the match. */
  close(): void;
}

export interface ConnectOptions {
  readonly view?: MatchViewOptions;
  /** `auto` (default: `?transport=` of the page, else WebTransport first), `ws` or `wt`. */
  readonly transport?: TransportChoice;
  readonly session?: Partial<Pick<SessionOptions, 'pingIntervalMs' | 'silenceTimeoutMs' | 'connectTimeoutMs' | 'backoff'>>;
}

/**
 * Join a match: `url` as for `matchSocketUrl`, `token` a rejoin token (16 bytes or 32 hex
 * digits, e.g. `client.session.tokenHex` kept from an earlier visit).
 */
export function connect(
  url: string,
  role: Role,
  name: string,
  token?: Uint8Array | string | null,
  options: ConnectOptions = {},
): NetClient {
  const socketUrl = matchSocketUrl(url, role, name);
  const tokenBytes = typeof token === 'string' ? fromHex(token) : (token ?? null);
  const session = new Session({
    role,
    name,
    token: tokenBytes,
    dial: chooseDialer(options.transport ?? transportChoice(globalThis.location?.search ?? ''), url, socketUrl, role, name),
    now: () => performance.now(),
    ...options.session,
  });
  const view = new NetMatchView(session, options.view);
  const gaps = new SnapshotGaps();
  session.subscribe({ table: (_t, nowMs) => gaps.arrived(nowMs) });
  let timer: ReturnType<typeof setInterval> | null = null;
  const stop = (): void => {
    if (timer !== null) clearInterval(timer);
    timer = null;
  };
  const ready = new Promise<MatchView>((resolve, reject) => {
    const off = session.subscribe({
      welcome: () => {
        off();
        resolve(view);
      },
      status: (s) => {
        if (s.state === 'closed') {
          stop();
          off();
          reject(new Error(s.problem === null ? 'closed' : describeProblem(s.problem)));
        }
      },
    });
  });
  // A rejected `ready` nobody awaits must not surface as an unhandled rejection.
  ready.catch(() => undefined);
  session.start();
  timer = setInterval(() => session.update(), UPDATE_INTERVAL_MS);
  return {
    session,
    view,
    gaps,
    ready,
    setButtons: (bits) => session.setButtons(bits),
    press: (bits) => session.press(bits),
    close: () => {
      stop();
      session.close();
    },
  };
}
