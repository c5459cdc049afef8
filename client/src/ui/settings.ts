/**
 * Settings remembered across visits: the view (κ shown or split, projection, camera, overlays),
 * the sound (volume, mute), the key bindings and whether the help has been seen, kept as one
 * versioned JSON record in localStorage under {@link SETTINGS_KEY}.
 *
 * Reading never throws: a missing, unreadable or malformed record gives the defaults, and a
 * record with some bad fields (or of another version) keeps the fields that still validate and
 * takes the default for the rest. Writing is best effort (private mode, a full quota: the
 * settings last for the visit). Also here: the pure rules for rebinding a key and for how a
 * saved view and the URL combine (the URL's explicit choice wins for that visit).
 */

import { SURFACE_KAPPA } from '../content.generated';
import type { SurfaceName } from '../geom/surface';
import type { CameraMode } from '../render/camera';
import { ACTIONS, type Action, type Bindings, DEFAULT_BINDINGS, MAX_KEYS_PER_ACTION, RESERVED_CODES } from './input';
import { type UrlState, shownKappa } from './url';

export const SETTINGS_KEY = 'kappa.settings';
export const SETTINGS_VERSION = 1;

export interface Settings {
  /** The split view (all three geometries side by side). */
  readonly split: boolean;
  /** The single view's κ; null: the match's own surface. */
  readonly kappa: number | null;
  /** Projection parameter u ∈ [0, 1]. */
  readonly projection: number;
  readonly camera: CameraMode;
  readonly overlays: boolean;
  /** Master volume ∈ [0, 1]. */
  readonly volume: number;
  readonly muted: boolean;
  readonly bindings: Bindings;
  /** The help overlay has been shown once (it opens by itself on the first visit). */
  readonly helpSeen: boolean;
}

export const DEFAULT_SETTINGS: Settings = {
  split: false,
  kappa: null,
  projection: 0.5,
  camera: 'domain',
  overlays: false,
  volume: 0.7,
  muted: false,
  bindings: DEFAULT_BINDINGS,
  helpSeen: false,
};

type Rec = Readonly<Record<string, unknown>>;

function isRecord(x: unknown): x is Rec {
  return typeof x === 'object' && x !== null && !Array.isArray(x);
}

function inRange(x: unknown, lo: number, hi: number): x is number {
  return typeof x === 'number' && Number.isFinite(x) && x >= lo && x <= hi;
}

/** A key code a binding may hold: a `KeyboardEvent.code`-shaped name, not one the app keeps. */
export function isBindableCode(code: unknown): code is string {
  return typeof code === 'string' && /^[A-Z][A-Za-z0-9]{0,31}$/.test(code) && !RESERVED_CODES.has(code);
}

function actionKeys(x: unknown): readonly string[] | null {
  if (!Array.isArray(x) || x.length === 0 || x.length > MAX_KEYS_PER_ACTION) {
    return null;
  }
  const keys: string[] = [];
  for (const k of x as unknown[]) {
    if (!isBindableCode(k) || keys.includes(k)) {
      return null;
    }
    keys.push(k);
  }
  return keys;
}

/** Whether no key is bound to two actions and every action has a key. */
export function bindingsConsistent(b: Bindings): boolean {
  const seen = new Set<string>();
  for (const a of ACTIONS) {
    if (b[a].length === 0) {
      return false;
    }
    for (const k of b[a]) {
      if (seen.has(k)) {
        return false;
      }
      seen.add(k);
    }
  }
  return true;
}

/** Bindings from stored data: each valid action kept, the rest from `base`; all `base` if they then clash. */
function parseBindings(x: unknown, base: Bindings): Bindings {
  if (!isRecord(x)) {
    return base;
  }
  const out = {} as Record<Action, readonly string[]>;
  for (const a of ACTIONS) {
    out[a] = actionKeys(x[a]) ?? base[a];
  }
  return bindingsConsistent(out) ? out : base;
}

/**
 * The settings in a stored record (a JSON string or null), field by field: a field that does not
 * validate takes its value from `base` (the defaults unless told). Never throws.
 */
export function parseSettings(text: string | null, base: Settings = DEFAULT_SETTINGS): Settings {
  if (text === null) {
    return base;
  }
  let raw: unknown;
  try {
    raw = JSON.parse(text);
  } catch {
    return base;
  }
  if (!isRecord(raw)) {
    return base;
  }
  const d = base;
  const bool = (k: string, fallback: boolean): boolean => (typeof raw[k] === 'boolean' ? (raw[k] as boolean) : fallback);
  const kappa = raw['kappa'];
  const camera = raw['camera'];
  return {
    split: bool('split', d.split),
    kappa: kappa === null || inRange(kappa, -1, 1) ? kappa : d.kappa,
    projection: inRange(raw['projection'], 0, 1) ? raw['projection'] : d.projection,
    camera: camera === 'domain' || camera === 'follow' ? camera : d.camera,
    overlays: bool('overlays', d.overlays),
    volume: inRange(raw['volume'], 0, 1) ? raw['volume'] : d.volume,
    muted: bool('muted', d.muted),
    bindings: parseBindings(raw['bindings'], d.bindings),
    helpSeen: bool('helpSeen', d.helpSeen),
  };
}

/** The stored record of a set of settings. */
export function formatSettings(s: Settings): string {
  return JSON.stringify({ v: SETTINGS_VERSION, ...s });
}

/**
 * Bind `code` to slot `index` of `action` (index = its key count: one more key, up to the
 * maximum). A key another action held moves here, and that action takes the key this slot had,
 * so every action keeps a key. Null if the code is reserved or malformed, or the slot is out of range.
 */
export function rebind(b: Bindings, action: Action, index: number, code: string): Bindings | null {
  const own = b[action];
  if (!isBindableCode(code) || !Number.isInteger(index) || index < 0 || index > own.length || index >= MAX_KEYS_PER_ACTION) {
    return null;
  }
  const old = own[index];
  if (old === code) {
    return b;
  }
  const out = {} as Record<Action, string[]>;
  for (const a of ACTIONS) {
    out[a] = [...b[a]];
  }
  for (const a of ACTIONS) {
    if (a === action) {
      continue;
    }
    const at = out[a].indexOf(code);
    if (at >= 0) {
      if (old !== undefined && !out[a].includes(old)) {
        out[a][at] = old;
      } else {
        out[a].splice(at, 1);
      }
    }
  }
  const mine = [...own];
  mine[index] = code;
  // the key may already be another slot of this action: it now lives in the slot chosen
  out[action] = mine.filter((k, i) => k !== code || i === index);
  return bindingsConsistent(out) ? out : null;
}

/** The view a visit opens with (the shape of the app's view settings). */
export interface InitialView {
  split: boolean;
  kappa: number;
  projection: number;
  camera: CameraMode;
  overlays: boolean;
}

/**
 * The saved view, except where the URL makes an explicit choice (`view=`/`kappa=`, `cam=`,
 * `proj=`, `overlays=1`): the URL wins for that visit. `sim` is the match's own surface (what a
 * saved "own surface" κ means).
 */
export function initialView(url: UrlState, saved: Settings, sim: SurfaceName): InitialView {
  const urlView = url.view !== null || url.kappa !== null;
  return {
    split: urlView ? url.view === 'split' : saved.split,
    kappa: urlView ? shownKappa(url, sim) : (saved.kappa ?? SURFACE_KAPPA[sim]),
    projection: url.projection ?? saved.projection,
    camera: url.camera ?? saved.camera,
    overlays: url.overlays || saved.overlays,
  };
}

/** localStorage, or null where it cannot be reached (sandboxed frames, some private modes). */
export function browserStorage(): Storage | null {
  try {
    return typeof localStorage === 'undefined' ? null : localStorage;
  } catch {
    return null;
  }
}

/** The settings of this page: read once, written on every change, observers told. */
export class SettingsStore {
  private current: Settings;
  private readonly listeners = new Set<(s: Settings) => void>();

  constructor(
    private readonly storage: Storage | null,
    private readonly key: string = SETTINGS_KEY,
  ) {
    let text: string | null;
    try {
      text = storage?.getItem(key) ?? null;
    } catch {
      text = null;
    }
    this.current = parseSettings(text);
  }

  get value(): Settings {
    return this.current;
  }

  /** Change some fields (each validated as a stored one would be), save, tell the observers. */
  update(patch: Partial<Settings>): Settings {
    this.current = parseSettings(formatSettings({ ...this.current, ...patch }), this.current);
    try {
      this.storage?.setItem(this.key, formatSettings(this.current));
    } catch {
      // a full quota or a blocked storage: the change lasts for this visit
    }
    for (const f of this.listeners) {
      f(this.current);
    }
    return this.current;
  }

  /** Observe changes; returns the unsubscribe. */
  subscribe(f: (s: Settings) => void): () => void {
    this.listeners.add(f);
    return () => this.listeners.delete(f);
  }
}
