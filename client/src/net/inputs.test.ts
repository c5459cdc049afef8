// The input bookkeeping alone (the session's tests drive it through a transport): consecutive
// runs and gaps, the repetition bound, acknowledgement, the prediction history's window, latched
// presses, and the lead's target and slew.

import { describe, expect, it } from 'vitest';
import { MAX_INPUTS_PER_MESSAGE } from 'kappa-proto';
import { DEFAULT_RTT_MS, INPUT_HISTORY_TICKS, INPUT_MARGIN_TICKS, InputLead, InputQueue, LEAD_MAX_SLEW, targetLead } from './inputs';

describe('InputQueue', () => {
  it('generates one input per new tick and repeats the unacknowledged run', () => {
    const q = new InputQueue();
    q.setButtons(0b0100);
    const a = q.generate(10);
    expect(a).toEqual({ type: 'Input', seq: 1, tick: 10, buttons: [0b0100] });
    expect(q.generate(10)).toBeNull();
    expect(q.generate(9)).toBeNull();
    q.setButtons(0b0001);
    expect(q.generate(12)).toEqual({ type: 'Input', seq: 3, tick: 12, buttons: [0b0100, 0b0001, 0b0001] });
    expect(q.newestTick).toBe(12);
    expect(q.pending.map((i) => i.tick)).toEqual([10, 11, 12]);
  });

  it('drops the acknowledged inputs, and the run after a stall longer than one message', () => {
    const q = new InputQueue();
    q.generate(1);
    q.generate(3);
    q.acknowledge(2);
    expect(q.pending.map((i) => i.tick)).toEqual([3]);
    q.acknowledge(0);
    expect(q.pending.map((i) => i.tick)).toEqual([3]);
    const m = q.generate(3 + 10 * MAX_INPUTS_PER_MESSAGE);
    expect(m?.buttons.length).toBe(MAX_INPUTS_PER_MESSAGE);
    expect(q.pending[0]?.tick).toBe(3 + 9 * MAX_INPUTS_PER_MESSAGE + 1);
  });

  it('keeps at most MAX_INPUTS_PER_MESSAGE unacknowledged inputs', () => {
    const q = new InputQueue();
    for (let t = 1; t <= 3 * MAX_INPUTS_PER_MESSAGE; t++) q.generate(t);
    expect(q.pending.length).toBe(MAX_INPUTS_PER_MESSAGE);
    expect(q.pending[0]?.tick).toBe(2 * MAX_INPUTS_PER_MESSAGE + 1);
  });

  it('counts a press once, for the next tick, even when released before it', () => {
    const q = new InputQueue();
    q.press(0b1000);
    expect(q.buttons).toBe(0b1000);
    q.generate(1);
    q.generate(2);
    expect(q.inputAt(1)).toBe(0b1000);
    expect(q.inputAt(2)).toBe(0);
    expect(q.inputAt(3)).toBeNull();
  });

  it('keeps INPUT_HISTORY_TICKS of history and forgets the connection on reset', () => {
    const q = new InputQueue();
    const last = INPUT_HISTORY_TICKS + 50;
    for (let t = 1; t <= last; t++) q.generate(t);
    expect(q.inputAt(last - INPUT_HISTORY_TICKS)).toBeNull();
    expect(q.inputAt(last - INPUT_HISTORY_TICKS + 1)).toBe(0);
    q.setButtons(0b0010);
    q.reset();
    expect(q.newestTick).toBeNull();
    expect(q.pending).toEqual([]);
    expect(q.inputAt(last)).toBeNull();
    expect(q.buttons).toBe(0b0010);
    expect(q.generate(5)?.seq).toBe(last + 1);
  });
});

describe('InputLead', () => {
  it('aims at RTT/2 in ticks plus the margin, with a default RTT before a sample', () => {
    expect(targetLead(60, 60)).toBeCloseTo(1.8 + INPUT_MARGIN_TICKS, 12);
    expect(targetLead(Number.NaN, 60)).toBeCloseTo(DEFAULT_RTT_MS / 2 / (1000 / 60) + INPUT_MARGIN_TICKS, 12);
  });

  it('moves toward the target by at most LEAD_MAX_SLEW per tick, and not before start', () => {
    const lead = new InputLead();
    lead.advance(100, 60, 60);
    expect(lead.value).toBeNaN();
    lead.start(10, 0);
    lead.advance(1000, 60, 60);
    expect(lead.value).toBeCloseTo(10 - LEAD_MAX_SLEW * 60, 12);
    lead.advance(1000 + 1e6, 60, 60);
    expect(lead.value).toBeCloseTo(targetLead(60, 60), 12);
    lead.reset();
    expect(lead.value).toBeNaN();
  });
});
