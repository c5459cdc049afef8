// Key bindings → buttons and readable key names (ui/input.ts).

import { describe, expect, it } from 'vitest';
import { DEFAULT_BINDINGS, FIRE, LEFT, RESERVED_CODES, RIGHT, THRUST, buttonsFromKeys, keyLabel, keyMap } from './input';

describe('keyMap', () => {
  it('maps the default bindings as the game always did', () => {
    const m = keyMap(DEFAULT_BINDINGS);
    expect(Object.fromEntries(m)).toEqual({ ArrowLeft: LEFT, KeyA: LEFT, ArrowRight: RIGHT, KeyD: RIGHT, ArrowUp: THRUST, KeyW: THRUST, Space: FIRE });
  });

  it('follows remapped keys', () => {
    const m = keyMap({ ...DEFAULT_BINDINGS, fire: ['KeyJ', 'Enter'] });
    expect(buttonsFromKeys(new Set(['KeyJ', 'ArrowUp']), m)).toBe(FIRE | THRUST);
    expect(buttonsFromKeys(new Set(['Space']), m)).toBe(0);
    expect(buttonsFromKeys(new Set(['Enter']), m)).toBe(FIRE);
  });

  it('binds none of the reserved keys by default', () => {
    for (const code of keyMap(DEFAULT_BINDINGS).keys()) {
      expect(RESERVED_CODES.has(code)).toBe(false);
    }
  });
});

describe('keyLabel', () => {
  it('names keys as a person reads them', () => {
    expect(keyLabel('KeyA')).toBe('A');
    expect(keyLabel('Digit7')).toBe('7');
    expect(keyLabel('ArrowLeft')).toBe('←');
    expect(keyLabel('ArrowUp')).toBe('↑');
    expect(keyLabel('Numpad4')).toBe('Num 4');
    expect(keyLabel('ShiftLeft')).toBe('Left Shift');
    expect(keyLabel('ControlRight')).toBe('Right Ctrl');
    expect(keyLabel('Space')).toBe('Space');
  });
});
