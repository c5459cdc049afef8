/** ui/hud.ts: the panel that carries the name tags (`tagPanel`). */
import { describe, expect, it } from 'vitest';
import { tagPanel } from './hud';

describe('tagPanel', () => {
  it('split view: the panel showing the simulated κ', () => {
    const split = [-1, 0, 1];
    expect(tagPanel(3, (p) => split[p] as number, 1)).toBe(2);
    expect(tagPanel(3, (p) => split[p] as number, -1)).toBe(0);
    expect(tagPanel(3, (p) => split[p] as number, 0)).toBe(1);
  });
  it('one panel in another κ: that panel', () => {
    expect(tagPanel(1, () => 0.7, -1)).toBe(0);
  });
});
