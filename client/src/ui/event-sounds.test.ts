import { describe, expect, it } from 'vitest';

import type { Where } from '../audio/spatial';
import { copyIsometry, newIsometry } from '../geom/isometry';
import { chartRadius } from '../geom/metric';
import { fromPoseInto } from '../geom/pose';
import { surface } from '../geom/surface';
import { newFeedbackEvent, resetFeedbackEvent } from '../net/feedback';
import { EventSounds, newWhereScratch, whereFrom } from './event-sounds';

const pose = (k: number, x: number, y: number, theta: number, parity: 0 | 1 = 0) =>
  fromPoseInto(k, x, y, theta, parity, newIsometry());

describe('whereFrom', () => {
  const t = newWhereScratch();

  it('gives the bearing in the ship frame: ahead 0, left +π/2, behind ±π', () => {
    const s = surface('torus');
    const own = pose(0, 0, 0, 0);
    expect(whereFrom(s, own, pose(0, 0.2, 0, 1), t).bearing).toBeCloseTo(0, 12);
    expect(whereFrom(s, own, pose(0, 0, 0.2, 0), t).bearing).toBeCloseTo(Math.PI / 2, 12);
    expect(Math.abs(whereFrom(s, own, pose(0, -0.2, 0, 0), t).bearing)).toBeCloseTo(Math.PI, 12);
    // a ship turned to face +y hears a source on +y straight ahead
    expect(whereFrom(s, pose(0, 0, 0, Math.PI / 2), pose(0, 0, 0.2, 0), t).bearing).toBeCloseTo(0, 12);
  });

  it('gives metric distances (ds = 2|dz| at κ = 0) on every surface', () => {
    for (const name of ['torus', 'elliptic', 'genus2'] as const) {
      const s = surface(name);
      const w = whereFrom(s, pose(s.kappa, 0, 0, 0), pose(s.kappa, 0.1, 0, 0), t);
      const expected = 2 * (s.kappa === 0 ? 0.1 : s.kappa > 0 ? Math.atan(0.1) : Math.atanh(0.1));
      expect(w.distance).toBeCloseTo(expected, 12);
    }
  });

  it('hears a blast just across a glued edge close by, from that side', () => {
    const s = surface('torus');
    const edge = chartRadius(0, s.inradius); // the square's half side in the chart
    const own = pose(0, edge - 0.02, 0, 0); // near the +x edge, facing it
    const blast = pose(0, -edge + 0.02, 0, 0); // just across it, drawn at the far side of D
    const w = whereFrom(s, own, blast, t);
    expect(w.distance).toBeCloseTo(2 * 0.04, 9);
    expect(w.bearing).toBeCloseTo(0, 9);
  });

  it('hears a blast just across the RP² rim close by (its antipodal image, mirrored)', () => {
    const s = surface('elliptic');
    const own = pose(1, 0.95, 0, 0);
    const blast = pose(1, -0.97, 0, 0);
    const w = whereFrom(s, own, blast, t);
    // the image J(z) = −1/z̄ of −0.97 is 1/0.97 on the ray of the ship, ahead of it
    const expected = 2 * (Math.atan(1 / 0.97) - Math.atan(0.95));
    expect(w.distance).toBeCloseTo(expected, 9);
    expect(w.bearing).toBeCloseTo(0, 9);
  });

  it('swaps left and right for a mirrored ship (RP²)', () => {
    const s = surface('elliptic');
    const left = pose(1, 0, 0.2, 0);
    expect(whereFrom(s, pose(1, 0, 0, 0, 0), left, t).bearing).toBeCloseTo(Math.PI / 2, 12);
    expect(whereFrom(s, pose(1, 0, 0, 0, 1), left, t).bearing).toBeCloseTo(-Math.PI / 2, 12);
  });

  it('is centred at full gain without an own ship', () => {
    expect(whereFrom(surface('genus2'), null, pose(-1, 0.3, 0.1, 0), t)).toEqual({ bearing: 0, distance: 0 });
  });
});

describe('EventSounds', () => {
  function recorder() {
    const calls: string[] = [];
    const sink = {
      rockDestroyed: (size: number, w: Where) => calls.push(`rock ${size} ${w.distance.toFixed(3)}`),
      shipExploded: (w: Where) => calls.push(`ship ${w.distance.toFixed(3)}`),
      waveStarted: () => calls.push('wave'),
      roundOver: () => calls.push('round over'),
    };
    return { calls, sounds: new EventSounds(sink) };
  }

  it('plays one sound per explosion, by what exploded, and the wave', () => {
    const s = surface('torus');
    const { calls, sounds } = recorder();
    const e = newFeedbackEvent();
    resetFeedbackEvent(e, 'explode', 10);
    e.entityKind = 'rock';
    e.size = 2;
    e.hasPose = true;
    copyIsometry(e.pose, pose(0, 0.1, 0, 0));
    sounds.play(e, s, pose(0, 0, 0, 0));
    e.entityKind = 'ship';
    sounds.play(e, s, pose(0, 0, 0, 0));
    // the death that comes with a ship's explosion, a score and a spawn make no sound of their own
    for (const kind of ['death', 'score', 'spawn'] as const) {
      resetFeedbackEvent(e, kind, 11);
      sounds.play(e, s, null);
    }
    resetFeedbackEvent(e, 'wave', 12);
    sounds.play(e, s, null);
    expect(calls).toEqual(['rock 2 0.200', 'ship 0.200', 'wave']);
  });

  it('plays the round-over sound once when a round ends, not for its standings or the next start', () => {
    const { calls, sounds } = recorder();
    const e = newFeedbackEvent();
    for (const kind of ['roundEnded', 'standing', 'standing', 'roundStarted'] as const) {
      resetFeedbackEvent(e, kind, 20);
      sounds.play(e, surface('genus2'), null);
    }
    expect(calls).toEqual(['round over']);
  });

  it('stays silent for an explosion without a pose', () => {
    const { calls, sounds } = recorder();
    const e = resetFeedbackEvent(newFeedbackEvent(), 'explode', 1);
    e.entityKind = 'rock';
    e.hasPose = false;
    sounds.play(e, surface('torus'), null);
    expect(calls).toEqual([]);
  });
});
