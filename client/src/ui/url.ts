/**
 * Shareable URLs: `/?match=ID&role=player|spectator&view=torus|elliptic|genus2|split&kappa=…`
 * (plus `cam=domain|follow`, `proj=0…1`, `overlays=1`, `name=…`, and `demo=SURFACE` for the
 * offline demo match); a replay: `/?replay=ID&t=TICK` (or `replay_url=URL`, a file the page
 * fetches), with the same view parameters. Pure functions: parse and format, nothing else.
 */

import { SURFACE_KAPPA } from '../content.generated';
import { isSurfaceName } from '../geom/surface';
import type { SurfaceName } from '../geom/surface';
import type { CameraMode } from '../render/camera';
import { type ViewLayer, viewLayers } from '../render/viewmap';

export type Role = 'player' | 'spectator';
export type ViewChoice = SurfaceName | 'split';

/** Everything the URL can say. */
export interface UrlState {
  readonly match: string | null;
  readonly role: Role;
  /** A named geometry or the split view; null: the match's own surface. */
  readonly view: ViewChoice | null;
  /** A continuous κ in [−1, 1] (overrides `view` unless it is split). */
  readonly kappa: number | null;
  readonly camera: CameraMode | null;
  /** Projection parameter u ∈ [0, 1]. */
  readonly projection: number | null;
  readonly overlays: boolean;
  readonly name: string | null;
  /** Offline demo match on this surface. */
  readonly demo: SurfaceName | null;
  /** A finished match's replay id (`GET /api/replays/{id}`). */
  readonly replay?: string | null;
  /** A replay file's URL (same origin or CORS-enabled). */
  readonly replayUrl?: string | null;
  /** The replay's tick to open at (`t=` ticks, or `t=12.5s` seconds). */
  readonly t?: number | null;
}

function num(s: string | null, lo: number, hi: number): number | null {
  if (s === null || s.trim() === '') {
    return null;
  }
  const x = Number(s);
  return Number.isFinite(x) ? Math.min(hi, Math.max(lo, x)) : null;
}

/** Parse a query string (`location.search`). Unknown or malformed values are ignored. */
export function parseUrl(search: string): UrlState {
  const q = new URLSearchParams(search);
  const view = q.get('view');
  const cam = q.get('cam');
  const demo = q.get('demo');
  const match = q.get('match');
  const replay = q.get('replay');
  return {
    match: match !== null && /^[A-Za-z0-9_-]{1,64}$/.test(match) ? match : null,
    role: q.get('role') === 'spectator' ? 'spectator' : 'player',
    view: view === 'split' ? 'split' : view !== null && isSurfaceName(view) ? view : null,
    kappa: num(q.get('kappa'), -1, 1),
    camera: cam === 'follow' || cam === 'domain' ? cam : null,
    projection: num(q.get('proj'), 0, 1),
    overlays: q.get('overlays') === '1',
    name: q.get('name'),
    demo: demo !== null && isSurfaceName(demo) ? demo : null,
    replay: replay !== null && /^[A-Za-z0-9_.-]{1,128}$/.test(replay) ? replay : null,
    replayUrl: q.get('replay_url'),
    t: replayTime(q.get('t')),
  };
}

/** `t=` as a tick: `600` ticks, or `10s` / `10.5s` seconds (60 ticks each); null if malformed. */
export function replayTime(s: string | null): number | null {
  if (s === null) return null;
  const m = /^(\d+(?:\.\d+)?)(s?)$/.exec(s.trim());
  if (m === null || m[1] === undefined) return null;
  const v = Number(m[1]);
  return Math.round(m[2] === 's' ? v * 60 : v);
}

/** The query string of a state (only what differs from the defaults). */
export function formatUrl(s: Partial<UrlState>): string {
  const q = new URLSearchParams();
  if (s.demo !== undefined && s.demo !== null) {
    q.set('demo', s.demo);
  }
  if (s.match !== undefined && s.match !== null) {
    q.set('match', s.match);
    q.set('role', s.role ?? 'player');
  }
  if (s.replay !== undefined && s.replay !== null) {
    q.set('replay', s.replay);
  }
  if (s.replayUrl !== undefined && s.replayUrl !== null) {
    q.set('replay_url', s.replayUrl);
  }
  if (s.t !== undefined && s.t !== null) {
    q.set('t', String(Math.round(s.t)));
  }
  if (s.view !== undefined && s.view !== null) {
    q.set('view', s.view);
  }
  if (s.kappa !== undefined && s.kappa !== null) {
    q.set('kappa', String(Math.round(s.kappa * 1000) / 1000));
  }
  if (s.camera !== undefined && s.camera !== null) {
    q.set('cam', s.camera);
  }
  if (s.projection !== undefined && s.projection !== null) {
    q.set('proj', String(Math.round(s.projection * 1000) / 1000));
  }
  if (s.overlays === true) {
    q.set('overlays', '1');
  }
  if (s.name !== undefined && s.name !== null && s.name !== '') {
    q.set('name', s.name);
  }
  const t = q.toString();
  return t === '' ? '/' : `/?${t}`;
}

/** The single-panel κ a state asks for, given the match's own surface. */
export function shownKappa(s: UrlState, sim: SurfaceName): number {
  if (s.kappa !== null) {
    return s.kappa;
  }
  if (s.view !== null && s.view !== 'split') {
    return SURFACE_KAPPA[s.view];
  }
  return SURFACE_KAPPA[sim];
}

/**
 * What the join box accepts: a full link (`…?match=ID…`), a path, or a bare join code / id.
 * Returns the match id or code, or null.
 */
export function parseJoinInput(text: string): string | null {
  const t = text.trim();
  if (t === '') {
    return null;
  }
  const m = /[?&]match=([A-Za-z0-9_-]{1,64})/.exec(t);
  if (m !== null && m[1] !== undefined) {
    return m[1];
  }
  return /^[A-Za-z0-9_-]{1,64}$/.test(t) ? t : null;
}

/** A name for a geometry, with its κ. */
export function geometryLabel(kappa: number): string {
  const k = Math.round(kappa * 100) / 100;
  if (k === -1) {
    return 'hyperbolic κ = −1 (genus-2 surface)';
  }
  if (k === 0) {
    return 'Euclidean κ = 0 (flat torus)';
  }
  if (k === 1) {
    return 'elliptic κ = +1 (RP²)';
  }
  const s = k < 0 ? `−${Math.abs(k).toFixed(2)}` : `+${k.toFixed(2)}`;
  const name = (n: string): string => (n === 'genus2' ? 'genus-2' : n === 'elliptic' ? 'RP²' : 'torus');
  const layers = viewLayers(kappa);
  if (layers.length === 1) {
    return `κ = ${s} (morph, wraps as the ${name((layers[0] as ViewLayer).surface.name)})`;
  }
  const [a, b] = layers as [ViewLayer, ViewLayer];
  return `κ = ${s} (morph, wrapping cross-fades: ${name(a.surface.name)} ${Math.round(100 * a.weight)} %, ${name(b.surface.name)} ${Math.round(100 * b.weight)} %)`;
}
