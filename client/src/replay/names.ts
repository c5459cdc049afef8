/**
 * The players' names in a replay: the name records the engine returns (`kr_names`:
 * `[[tick, slot, "name"], …]` in file order, a name holding from its tick on; none in a version 3
 * file or a spectator's live log), parsed (`parseNames`), and a slot's name at a tick (`nameAt`,
 * `player N` without one), which the playback bar (viewer.ts) writes in its follow menu and markers.
 */

/** One name record: from `tick` on, slot `slot`'s player is called `name`. */
export interface NameRecord {
  readonly tick: number;
  readonly slot: number;
  readonly name: string;
}

/** `kr_names`' JSON as records; throws on anything else. */
export function parseNames(json: string): NameRecord[] {
  const raw: unknown = JSON.parse(json);
  if (!Array.isArray(raw)) throw new Error('replay names: not an array');
  return raw.map((r: unknown) => {
    if (!Array.isArray(r) || typeof r[0] !== 'number' || typeof r[1] !== 'number' || typeof r[2] !== 'string') {
      throw new Error('replay names: not a [tick, slot, name] record');
    }
    return { tick: r[0], slot: r[1], name: r[2] };
  });
}

/** The name of slot `slot` at `tick` (its last record up to then; `tick` omitted: the last of all), else `player N`. */
export function nameAt(names: readonly NameRecord[], slot: number, tick = Infinity): string {
  let found: string | null = null;
  for (const n of names) {
    if (n.tick > tick) break;
    if (n.slot === slot) found = n.name;
  }
  return found ?? `player ${slot + 1}`;
}
