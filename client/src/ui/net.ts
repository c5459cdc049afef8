/**
 * The bridge to the network layer (`src/net`, written separately): `connect(url, role, name,
 * token?)` from `src/net/ws.ts` gives a `MatchView` and a way to send the buttons. The module is
 * looked up with `import.meta.glob`, so this client builds and runs (lobby, demo) before it
 * exists, and uses it as soon as it does. A spectator's connection also collects the match's
 * input log (MatchLog chunks, from before the first Welcome on) into a `LiveLog`, which the
 * instant replay (replay/rewind.ts) re-runs.
 */

import type { MatchLog } from 'kappa-proto';
import { SnapshotGaps } from '../net/gaps';
import type { MatchView } from '../net/view';
import { LiveLog } from '../replay/live-log';
import type { Role } from './url';

/** What the match screen needs from a connection. */
export interface Connection {
  readonly view: MatchView;
  /** Send the held buttons (bits: 1 left, 2 right, 4 thrust, 8 fire). */
  setButtons(bits: number): void;
  close(): void;
  /** The rejoin token (hex), once the server gave one. */
  token(): string | null;
  /** A spectator's input log of the match so far (null: a player, who gets none). */
  readonly liveLog: LiveLog | null;
  /** The gaps between snapshot tables arriving (null if the network layer keeps none). */
  readonly gaps: SnapshotGaps | null;
}

/** Collect the session's MatchLog chunks (subscribed before the socket opens, so none is missed). */
function collectLiveLog(session: unknown): LiveLog | null {
  const subscribe = method(session, ['subscribe']);
  if (subscribe === null) return null;
  const log = new LiveLog();
  subscribe({ matchLog: (m: MatchLog) => log.add(m) });
  return log;
}

type Loader = () => Promise<unknown>;
const modules: Record<string, Loader> = import.meta.glob('../net/ws.ts');

/** Whether the network layer is built into this client. */
export function netAvailable(): boolean {
  return modules['../net/ws.ts'] !== undefined;
}

function isMatchView(x: unknown): x is MatchView {
  return typeof x === 'object' && x !== null && typeof (x as { entities?: unknown }).entities === 'function' && typeof (x as { players?: unknown }).players === 'function';
}

type Fn = (...args: unknown[]) => unknown;

function method(o: unknown, names: readonly string[]): Fn | null {
  if (typeof o !== 'object' || o === null) {
    return null;
  }
  for (const n of names) {
    const f = (o as Record<string, unknown>)[n];
    if (typeof f === 'function') {
      return (f as Fn).bind(o);
    }
  }
  return null;
}

/** Connect, or null if the network layer is not in this build. Throws what `connect` throws. */
export async function openConnection(url: string, role: Role, name: string, token?: string): Promise<Connection | null> {
  const load = modules['../net/ws.ts'];
  if (load === undefined) {
    return null;
  }
  const mod = (await load()) as Record<string, unknown>;
  const connect = mod['connect'];
  if (typeof connect !== 'function') {
    throw new Error('src/net/ws.ts has no connect()');
  }
  const r: unknown = await (connect as Fn)(url, role, name, token);
  const liveLog = role === 'spectator' ? collectLiveLog((r as { session?: unknown }).session) : null;
  // the view knows its surface at the first Welcome: wait for it when the client says when
  const ready = (r as { ready?: unknown }).ready;
  if (ready instanceof Promise) {
    await ready;
  }
  const view = isMatchView(r) ? r : isMatchView((r as { view?: unknown }).view) ? (r as { view: MatchView }).view : null;
  if (view === null) {
    throw new Error('connect() gave no MatchView');
  }
  const send = method(r, ['setButtons', 'sendButtons', 'buttons', 'input', 'send']);
  const close = method(r, ['close', 'disconnect', 'dispose']);
  const session = (r as { session?: { tokenHex?: unknown } }).session;
  const gaps = (r as { gaps?: unknown }).gaps;
  return {
    view,
    liveLog,
    gaps: gaps instanceof SnapshotGaps ? gaps : null,
    token: () => (typeof session?.tokenHex === 'string' ? session.tokenHex : null),
    setButtons: (bits) => {
      send?.(bits);
    },
    close: () => {
      close?.();
    },
  };
}
