// Feedback events: the match view turns the server's game events into located, named feedback
// events (a scripted fake server over a fake network), released when the display reaches them;
// the queue's ring and pool.

import { describe, expect, it } from 'vitest';
import { dequantizeSpeed, quantizeSpeed } from 'kappa-proto';
import { type Isometry, origin } from '../geom/isometry';
import { chartRadius } from '../geom/metric';
import { type SurfaceName, surface as surfaceOf } from '../geom/surface';
import { type FeedbackEvent, FeedbackQueue } from './feedback';
import { NetMatchView } from './match-view';
import { Session } from './session';
import { Sim } from './testing/harness';

const SURFACES: readonly SurfaceName[] = ['torus', 'elliptic', 'genus2'];

function setup(name: SurfaceName, players = 1) {
  const sim = new Sim({ surface: name, delayMs: () => 35 });
  const sessions: Session[] = [];
  const views: NetMatchView[] = [];
  for (let i = 0; i < players; i++) {
    const session = new Session({ role: 'player', name: `p${i}`, dial: sim.server.dial, now: () => sim.clock.now });
    views.push(new NetMatchView(session));
    sessions.push(sim.add(session));
    sim.advance(50);
  }
  const out: FeedbackEvent[] = [];
  const got: FeedbackEvent[] = [];
  let early = 0;
  const view = views[0] as NetMatchView;
  // every frame, like the app: entities (sets the display tick), then the feedback
  sim.onFrame = (now) => {
    view.entities(now, []);
    const n = view.drainFeedback(out);
    for (let i = 0; i < n; i++) {
      const e = out[i] as FeedbackEvent;
      got.push({ ...e, pose: { alpha: { ...e.pose.alpha }, beta: { ...e.pose.beta }, parity: e.pose.parity } });
      // the own ship's explosion and death at once (it is drawn ahead), the rest at the display tick
      const own = e.mine || (e.kind === 'explode' && e.entityKind === 'ship' && e.slot === view.mySlot);
      if (!own) expect(e.tick).toBeLessThanOrEqual(view.displayTick);
      early += own && e.tick > view.displayTick ? 1 : 0;
    }
  };
  return { sim, view, sessions, got, early: () => early };
}

/** A point at 90 % of the inradius toward side 0, and the heading that crosses it. */
function nearSide(name: SurfaceName): { x: number; y: number; theta: number } {
  const s = surfaceOf(name);
  const n = s.sides[0]?.normal ?? [0, 1, 0];
  const len = Math.hypot(n[1], n[2]);
  const dx = len > 0 ? n[1] / len : 1;
  const dy = len > 0 ? n[2] / len : 0;
  const r = 0.9 * chartRadius(s.kappa, s.inradius);
  return { x: r * dx, y: r * dy, theta: Math.atan2(dy, dx) };
}

function distance(name: SurfaceName, a: Isometry, b: Isometry): number {
  return surfaceOf(name).distanceReduced(origin(a), origin(b));
}

describe('feedback events from the match view', () => {
  for (const name of SURFACES) {
    it(`${name}: a destroyed rock explodes where it was, once, when the display reaches it`, () => {
      const { sim, view, got } = setup(name);
      const speed = dequantizeSpeed(quantizeSpeed(0.3));
      const id = sim.server.addRock(0.15, -0.1, 1.0, speed, 1);
      sim.advance(1500);
      let hitTick = -1;
      let before: Isometry | null = null;
      sim.server.afterTick = (tick) => {
        if (hitTick < 0 && (tick + 1) % sim.server.interval === 0) {
          hitTick = tick;
          before = sim.server.truth(id, tick) ?? null;
          // as world.rs sends a hit rock: its Destroy, then the Split naming its children
          sim.server.destroy(id);
          sim.server.emit({ kind: 'split', parent: id, a: 9001, b: 9002 });
          sim.server.award(0, 50);
        }
      };
      sim.advance(100);
      // the event went out with the next snapshot; the display is still behind it
      expect(hitTick).toBeGreaterThan(0);
      expect(got.filter((e) => e.kind === 'explode')).toHaveLength(0);
      sim.advance(300);
      const ex = got.filter((e) => e.kind === 'explode');
      expect(ex).toHaveLength(1);
      const e = ex[0] as FeedbackEvent;
      expect(e.tick).toBe(hitTick + 1);
      expect(e.id).toBe(id);
      expect(e.entityKind).toBe('rock');
      expect(e.size).toBe(1);
      expect(e.slot).toBe(-1);
      expect(e.hasPose).toBe(true);
      if (before === null) throw new Error('no truth');
      // one tick past the last true pose, within the quantization error
      const d = distance(name, e.pose, before);
      expect(d).toBeGreaterThan(0.5 * speed * sim.server.predictor.constants.tick);
      expect(d).toBeLessThan(speed * sim.server.predictor.constants.tick + 3e-3);
      expect(surfaceOf(name).contains(origin(e.pose))).toBe(true);
      expect(view.remotePose(id, e.tick + 1)).toBeNull();
      // the points for it are placed where the rock was hit (the pop-up's anchor)
      const score = got.find((g) => g.kind === 'score');
      expect(score?.points).toBe(50);
      expect(score?.hasPose).toBe(true);
      if (score === undefined) throw new Error('no score');
      expect(distance(name, score.pose, e.pose)).toBeLessThan(1e-12);
    });
  }

  for (const name of SURFACES) {
    for (const across of [true, false]) {
      it(`${name}: a kill by a bullet ${across ? 'across a glued side' : 'inside the domain'} names both players${across ? ' and says so' : ''}`, () => {
        const { sim, view, got, early } = setup(name, 2);
        sim.advance(1000);
        const speed = dequantizeSpeed(quantizeSpeed(1.4));
        const at = across ? nearSide(name) : { x: -0.1, y: 0.05, theta: 0.4 };
        const bullet = sim.server.addBullet(at.x, at.y, at.theta, speed, 1);
        sim.advance(across ? 500 : 150);
        const ship = sim.server.shipId(0);
        if (ship === undefined) throw new Error('no ship');
        sim.server.destroy(bullet);
        sim.server.destroy(ship);
        sim.server.emit({ kind: 'death', slot: 0, by: 1 });
        sim.server.award(1, 50);
        sim.advance(600);
        const deaths = got.filter((e) => e.kind === 'death');
        expect(deaths).toHaveLength(1);
        const d = deaths[0] as FeedbackEvent;
        expect(d.slot).toBe(0);
        expect(d.name).toBe('p0');
        expect(d.bySlot).toBe(1);
        expect(d.byName).toBe('p1');
        expect(d.mine).toBe(true);
        expect(d.acrossEdge).toBe(across);
        // the ship's explosion, but none for the bullet
        const ex = got.filter((e) => e.kind === 'explode');
        expect(ex.map((e) => e.id)).toEqual([ship]);
        expect(ex[0]?.entityKind).toBe('ship');
        expect(ex[0]?.slot).toBe(0);
        expect(ex[0]?.name).toBe('p0');
        const shot = got.filter((e) => e.kind === 'shot');
        expect(shot.map((e) => e.id)).toEqual([bullet]);
        const score = got.find((e) => e.kind === 'score');
        expect(score?.name).toBe('p1');
        expect(score?.score).toBe(50);
        expect(score?.points).toBe(50);
        // placed at the ship it killed
        expect(score?.hasPose).toBe(true);
        if (score === undefined || ex[0] === undefined) throw new Error('no score or explosion');
        expect(distance(name, score.pose, ex[0].pose)).toBeLessThan(1e-12);
        expect(view.displayTick).toBeGreaterThan(d.tick);
        // the own ship's death and explosion came before the display tick reached them
        expect(early()).toBe(2);
      });
    }
  }

  it('a death by a rock names no killer and leaves the glued-side flag unknown', () => {
    const { sim, got } = setup('torus');
    sim.advance(800);
    sim.server.emit({ kind: 'death', slot: 0, by: 0xff });
    sim.advance(400);
    const d = got.find((e) => e.kind === 'death');
    expect(d?.bySlot).toBe(-1);
    expect(d?.byName).toBe('');
    expect(d?.acrossEdge).toBeNull();
  });

  it('a kill by a bullet the view never saw leaves the glued-side flag unknown', () => {
    const { sim, got } = setup('genus2', 2);
    sim.advance(800);
    sim.server.emit({ kind: 'destroy', id: 777 });
    sim.server.emit({ kind: 'death', slot: 0, by: 1 });
    sim.advance(400);
    const d = got.find((e) => e.kind === 'death');
    expect(d?.byName).toBe('p1');
    expect(d?.acrossEdge).toBeNull();
  });

  it('scores carry the points added, waves their number, in order', () => {
    const { sim, got } = setup('elliptic');
    sim.advance(800);
    sim.server.award(0, 20);
    sim.server.award(0, 100);
    sim.server.emit({ kind: 'wave', number: 3 });
    sim.advance(300);
    sim.server.award(0, 50);
    sim.advance(300);
    const kinds = got.map((e) => e.kind);
    expect(kinds).toEqual(['score', 'score', 'wave', 'score']);
    expect(got.map((e) => e.points)).toEqual([20, 100, 0, 50]);
    expect(got.map((e) => e.score)).toEqual([20, 120, 0, 170]);
    expect(got[2]?.wave).toBe(3);
    // nothing was destroyed before them: no place to show them at
    expect(got.filter((e) => e.kind === 'score').every((e) => !e.hasPose)).toBe(true);
  });

  it('a round ends with its winner and countdown, one standing per player by rank, then the next starts', () => {
    const { sim, view, got } = setup('genus2', 2);
    sim.server.addRock(0.2, 0.1, 0, 0.001);
    sim.advance(800);
    sim.server.award(1, 70);
    sim.server.award(0, 20);
    sim.advance(300);
    sim.server.endRound('lastAlive', 300, { kills: 2, crossings: 5, mirroredCrossings: 1 });
    sim.advance(300);
    sim.server.startRound();
    sim.advance(300);
    const rounds = got.filter((e) => e.kind === 'roundEnded' || e.kind === 'standing' || e.kind === 'roundStarted');
    expect(rounds.map((e) => e.kind)).toEqual(['roundEnded', 'standing', 'standing', 'roundStarted']);
    const [ended, first, second, started] = rounds as [FeedbackEvent, FeedbackEvent, FeedbackEvent, FeedbackEvent];
    expect(ended).toMatchObject({ round: 1, reason: 'lastAlive', slot: 1, name: 'p1', nextInTicks: 300, mine: view.mySlot === 1 });
    expect([first.rank, first.slot, first.name, first.stats?.score, first.stats?.kills]).toEqual([1, 1, 'p1', 70, 2]);
    expect([second.rank, second.slot, second.name, second.stats?.score]).toEqual([2, 0, 'p0', 20]);
    expect(second.stats?.mirroredCrossings).toBe(1);
    expect(second.mine).toBe(view.mySlot === 0);
    expect(started.round).toBe(2);
    expect(started.tick).toBeGreaterThan(ended.tick);
    // the new round's clearing of the field removes the rock without an explosion
    expect(sim.server.rocks.size).toBe(0);
    expect(got.filter((e) => e.kind === 'explode')).toEqual([]);
  });
});

describe('feedback queue', () => {
  it('releases events up to a tick, in order, reusing the caller records', () => {
    const q = new FeedbackQueue(4);
    for (let t = 10; t < 13; t++) q.push('wave', t).wave = t;
    const out: FeedbackEvent[] = [];
    expect(q.drain(10.5, out)).toBe(1);
    const first = out[0];
    expect(first?.wave).toBe(10);
    expect(q.drain(9, out)).toBe(0);
    expect(q.drain(20, out)).toBe(2);
    expect(out[0]).toBe(first); // the same record, refilled
    expect(out.map((e) => e.wave)).toEqual([11, 12]);
    expect(q.length).toBe(0);
    // appended after what another queue drained first
    q.push('wave', 30).wave = 30;
    expect(q.drain(30, out, 1)).toBe(2);
    expect(out.map((e) => e.wave)).toEqual([11, 30]);
  });

  it('drops the oldest when full and resets every field of a reused record', () => {
    const q = new FeedbackQueue(3);
    for (let t = 0; t < 5; t++) {
      const e = q.push('death', t);
      expect(e.acrossEdge).toBeNull();
      expect(e.name).toBe('');
      e.acrossEdge = true;
      e.name = `n${t}`;
      e.hasPose = true;
    }
    expect(q.dropped).toBe(2);
    const out: FeedbackEvent[] = [];
    expect(q.drain(Infinity, out)).toBe(3);
    expect(out.map((e) => e.name)).toEqual(['n2', 'n3', 'n4']);
    const fresh = q.push('wave', 9);
    expect(fresh.hasPose).toBe(false);
    expect(fresh.acrossEdge).toBeNull();
  });
});
