// Settings remembered across visits (ui/settings.ts): one versioned record in an in-memory
// Storage; bad or old data falls back field by field and never throws; key rebinding keeps every
// action playable; the URL's explicit view wins over the saved one.

import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { ACTIONS, DEFAULT_BINDINGS, RESERVED_CODES } from './input';
import {
  DEFAULT_SETTINGS,
  SETTINGS_KEY,
  SETTINGS_VERSION,
  SettingsStore,
  bindingsConsistent,
  formatSettings,
  initialView,
  parseSettings,
  rebind,
} from './settings';
import { parseUrl } from './url';

/** Storage in memory, with switches to make it fail as a blocked or full one does. */
class MemoryStorage implements Storage {
  private readonly data = new Map<string, string>();
  failReads = false;
  failWrites = false;
  get length(): number {
    return this.data.size;
  }
  clear(): void {
    this.data.clear();
  }
  getItem(key: string): string | null {
    if (this.failReads) {
      throw new DOMException('blocked', 'SecurityError');
    }
    return this.data.get(key) ?? null;
  }
  key(index: number): string | null {
    return [...this.data.keys()][index] ?? null;
  }
  removeItem(key: string): void {
    this.data.delete(key);
  }
  setItem(key: string, value: string): void {
    if (this.failWrites) {
      throw new DOMException('full', 'QuotaExceededError');
    }
    this.data.set(key, value);
  }
}

describe('parseSettings', () => {
  it('gives the defaults for nothing, garbage and non-records', () => {
    for (const text of [null, '', 'not json', '42', '"x"', 'null', '[1,2]', '{']) {
      expect(parseSettings(text)).toEqual(DEFAULT_SETTINGS);
    }
  });

  it('round-trips a record', () => {
    const s = { ...DEFAULT_SETTINGS, split: true, kappa: -0.4, projection: 0.2, camera: 'follow' as const, overlays: true, volume: 0.3, muted: true, helpSeen: true, bindings: { ...DEFAULT_BINDINGS, fire: ['KeyJ', 'Space'] } };
    const text = formatSettings(s);
    expect(JSON.parse(text).v).toBe(SETTINGS_VERSION);
    expect(parseSettings(text)).toEqual(s);
  });

  it('keeps the good fields of a record with bad ones', () => {
    const s = parseSettings(JSON.stringify({ v: 1, kappa: 7, projection: 0.9, camera: 'sideways', volume: '0.5', muted: true, overlays: 1, helpSeen: true }));
    expect(s).toEqual({ ...DEFAULT_SETTINGS, projection: 0.9, muted: true, helpSeen: true });
  });

  it('reads a record of another version field by field', () => {
    expect(parseSettings(JSON.stringify({ v: 0, volume: 0.25, sound: 'loud' }))).toEqual({ ...DEFAULT_SETTINGS, volume: 0.25 });
    expect(parseSettings(JSON.stringify({ volume: 0.25 }))).toEqual({ ...DEFAULT_SETTINGS, volume: 0.25 });
  });

  it('validates bindings action by action, and drops them all if they then clash', () => {
    const keep = (fire: unknown): unknown => parseSettings(JSON.stringify({ bindings: { ...DEFAULT_BINDINGS, fire } })).bindings.fire;
    expect(keep(['KeyJ'])).toEqual(['KeyJ']);
    expect(keep([])).toEqual(DEFAULT_BINDINGS.fire); // an action needs a key
    expect(keep(['KeyJ', 'KeyJ'])).toEqual(DEFAULT_BINDINGS.fire); // duplicates
    expect(keep(['KeyH'])).toEqual(DEFAULT_BINDINGS.fire); // the help key
    expect(keep(['KeyJ', 'KeyK', 'KeyL', 'KeyM'])).toEqual(DEFAULT_BINDINGS.fire); // too many
    expect(keep([3])).toEqual(DEFAULT_BINDINGS.fire);
    expect(keep('Space')).toEqual(DEFAULT_BINDINGS.fire);
    // fire stored on KeyA while left (malformed) falls back to its default, which holds KeyA
    const clash = parseSettings(JSON.stringify({ bindings: { ...DEFAULT_BINDINGS, left: 'x', fire: ['KeyA'] } }));
    expect(clash.bindings).toEqual(DEFAULT_BINDINGS);
  });

  it('never throws and always gives consistent settings, whatever is stored', () => {
    const anyJson = fc.jsonValue();
    const settingsLike = fc.record(
      {
        v: fc.integer(),
        split: fc.oneof(fc.boolean(), anyJson),
        kappa: fc.oneof(fc.double(), fc.constant(null), anyJson),
        projection: fc.double(),
        camera: fc.constantFrom('domain', 'follow', 'x'),
        volume: fc.double(),
        muted: fc.oneof(fc.boolean(), anyJson),
        bindings: fc.dictionary(fc.constantFrom(...ACTIONS), fc.array(fc.constantFrom('KeyA', 'KeyB', 'Space', 'KeyH', 'Tab', 'ArrowUp', ''), { maxLength: 4 })),
      },
      { requiredKeys: [] },
    );
    fc.assert(
      fc.property(fc.oneof(fc.string(), anyJson.map((j) => JSON.stringify(j)), settingsLike.map((j) => JSON.stringify(j))), (text) => {
        const s = parseSettings(text);
        expect(bindingsConsistent(s.bindings)).toBe(true);
        expect(s.volume).toBeGreaterThanOrEqual(0);
        expect(s.volume).toBeLessThanOrEqual(1);
        expect(s.projection).toBeGreaterThanOrEqual(0);
        expect(s.projection).toBeLessThanOrEqual(1);
        expect(s.kappa === null || (s.kappa >= -1 && s.kappa <= 1)).toBe(true);
        expect(['domain', 'follow']).toContain(s.camera);
        expect(parseSettings(formatSettings(s))).toEqual(s);
      }),
    );
  });
});

describe('SettingsStore', () => {
  it('saves every change and reads it back on the next visit', () => {
    const storage = new MemoryStorage();
    const first = new SettingsStore(storage);
    expect(first.value).toEqual(DEFAULT_SETTINGS);
    const seen: number[] = [];
    first.subscribe((s) => seen.push(s.volume));
    first.update({ volume: 0.4, muted: true });
    first.update({ camera: 'follow' });
    expect(seen).toEqual([0.4, 0.4]);
    expect(JSON.parse(storage.getItem(SETTINGS_KEY) ?? '{}').v).toBe(SETTINGS_VERSION);
    const next = new SettingsStore(storage);
    expect(next.value).toEqual({ ...DEFAULT_SETTINGS, volume: 0.4, muted: true, camera: 'follow' });
  });

  it('keeps the current value of a field an update gets wrong', () => {
    const store = new SettingsStore(new MemoryStorage());
    store.update({ volume: 0.3 });
    store.update({ volume: 7, projection: 0.1 });
    expect(store.value.volume).toBe(0.3);
    expect(store.value.projection).toBe(0.1);
  });

  it('works for the visit when storage is blocked or full', () => {
    const storage = new MemoryStorage();
    storage.setItem(SETTINGS_KEY, formatSettings({ ...DEFAULT_SETTINGS, volume: 0.2 }));
    storage.failReads = true;
    const blocked = new SettingsStore(storage);
    expect(blocked.value).toEqual(DEFAULT_SETTINGS);
    storage.failReads = false;
    storage.failWrites = true;
    const full = new SettingsStore(storage);
    expect(() => full.update({ muted: true })).not.toThrow();
    expect(full.value.muted).toBe(true);
    expect(new SettingsStore(null).update({ helpSeen: true }).helpSeen).toBe(true);
  });
});

describe('rebind', () => {
  it('replaces a slot and adds one', () => {
    expect(rebind(DEFAULT_BINDINGS, 'fire', 0, 'KeyJ')?.fire).toEqual(['KeyJ']);
    expect(rebind(DEFAULT_BINDINGS, 'fire', 1, 'KeyJ')?.fire).toEqual(['Space', 'KeyJ']);
    expect(rebind(DEFAULT_BINDINGS, 'fire', 0, 'Space')).toBe(DEFAULT_BINDINGS);
  });

  it("swaps with the action that held the key, so that it keeps one", () => {
    const b = rebind(DEFAULT_BINDINGS, 'fire', 0, 'ArrowUp');
    expect(b).toEqual({ ...DEFAULT_BINDINGS, thrust: ['Space', 'KeyW'], fire: ['ArrowUp'] });
    // adding a key another action holds takes it away from it (it keeps its other key)
    const c = rebind(DEFAULT_BINDINGS, 'fire', 1, 'KeyW');
    expect(c).toEqual({ ...DEFAULT_BINDINGS, thrust: ['ArrowUp'], fire: ['Space', 'KeyW'] });
    // ...unless it is its only key
    const only = { ...DEFAULT_BINDINGS, thrust: ['KeyW'] };
    expect(rebind(only, 'fire', 1, 'KeyW')).toBeNull();
  });

  it('moves a key within one action', () => {
    expect(rebind(DEFAULT_BINDINGS, 'left', 1, 'ArrowLeft')?.left).toEqual(['ArrowLeft']);
  });

  it('refuses reserved keys and slots out of range', () => {
    for (const code of RESERVED_CODES) {
      expect(rebind(DEFAULT_BINDINGS, 'fire', 0, code)).toBeNull();
    }
    expect(rebind(DEFAULT_BINDINGS, 'fire', 2, 'KeyJ')).toBeNull();
    expect(rebind(DEFAULT_BINDINGS, 'left', 3, 'KeyJ')).toBeNull();
    expect(rebind(DEFAULT_BINDINGS, 'left', -1, 'KeyJ')).toBeNull();
    expect(rebind(DEFAULT_BINDINGS, 'left', 0, '')).toBeNull();
  });

  it('keeps the bindings consistent over any sequence of rebinds', () => {
    const codes = ['KeyA', 'KeyD', 'KeyW', 'Space', 'ArrowUp', 'KeyJ', 'KeyK', 'ShiftLeft'];
    fc.assert(
      fc.property(fc.array(fc.tuple(fc.constantFrom(...ACTIONS), fc.nat(3), fc.constantFrom(...codes)), { maxLength: 30 }), (steps) => {
        let b = DEFAULT_BINDINGS;
        for (const [a, i, code] of steps) {
          const next = rebind(b, a, i, code);
          if (next !== null) {
            expect(bindingsConsistent(next)).toBe(true);
            expect(next[a]).toContain(code);
            b = next;
          }
        }
      }),
    );
  });
});

describe('initialView', () => {
  const saved = { ...DEFAULT_SETTINGS, split: false, kappa: 1, projection: 0.2, camera: 'follow' as const, overlays: true };

  it('opens with the saved view when the URL makes no choice', () => {
    expect(initialView(parseUrl('?match=m1'), saved, 'genus2')).toEqual({ split: false, kappa: 1, projection: 0.2, camera: 'follow', overlays: true });
    expect(initialView(parseUrl('?match=m1'), { ...saved, split: true }, 'torus').split).toBe(true);
  });

  it('shows the own surface by default', () => {
    expect(initialView(parseUrl('?match=m1'), DEFAULT_SETTINGS, 'genus2')).toEqual({ split: false, kappa: -1, projection: 0.5, camera: 'domain', overlays: false });
    expect(initialView(parseUrl('?demo=elliptic'), DEFAULT_SETTINGS, 'elliptic').kappa).toBe(1);
  });

  it("lets the URL's explicit choices win for the visit", () => {
    expect(initialView(parseUrl('?match=m1&view=torus'), saved, 'genus2')).toMatchObject({ split: false, kappa: 0 });
    expect(initialView(parseUrl('?match=m1&view=split'), saved, 'genus2').split).toBe(true);
    expect(initialView(parseUrl('?match=m1&kappa=-0.5'), { ...saved, split: true }, 'genus2')).toMatchObject({ split: false, kappa: -0.5 });
    expect(initialView(parseUrl('?match=m1&cam=domain&proj=0.9'), saved, 'genus2')).toMatchObject({ camera: 'domain', projection: 0.9 });
  });
});
