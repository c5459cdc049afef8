// The match view against the fake server over a fake network: remote entities drawn at the
// render delay are continuous across glued sides and across reference changes; the own ship,
// predicted at 100 ms RTT, matches the authoritative state and never jumps, also when a
// correction arrives.

import { describe, expect, it } from 'vitest';
import { compose, inverse, origin } from '../geom/isometry';
import { log } from '../geom/motion';
import type { Isometry } from '../geom/isometry';
import { chartRadius } from '../geom/metric';
import { surface as surfaceOf } from '../geom/surface';
import type { SurfaceName } from '../geom/surface';
import { interpolatePose } from '../geom/interpolate';
import { SPECTATOR_BATCH, dequantizeSpeed, quantizeSpeed } from 'kappa-proto';
import { NetMatchView } from './match-view';
import { Session } from './session';
import { Sim } from './testing/harness';
import type { ViewEntity } from './view';

const SURFACES: readonly SurfaceName[] = ['torus', 'elliptic', 'genus2'];

/** A deterministic jitter source in [0, 1). */
function lcg(seed: number): () => number {
  let x = seed >>> 0;
  return () => {
    x = (Math.imul(x, 1664525) + 1013904223) >>> 0;
    return x / 2 ** 32;
  };
}

function surfaceDistance(name: SurfaceName, a: Isometry, b: Isometry): number {
  return surfaceOf(name).distanceReduced(origin(a), origin(b));
}

/**
 * The motion from a to b as seen by the body: the twist of `a⁻¹·b'` (b lifted next to a), its
 * translation length and its rotation relative to parallel transport. (A chart heading is not
 * continuous across a glued side, and turns along a geodesic on a curved chart.)
 */
function bodyStep(name: SurfaceName, a: Isometry, b: Isometry): { dist: number; turn: number } {
  const s = surfaceOf(name);
  const lifted = s.nearestLift(a, b);
  if (lifted === null) throw new Error('no lift');
  const xi = log(s.kappa, compose(s.kappa, inverse(a), lifted));
  return { dist: Math.hypot(xi.v.re, xi.v.im), turn: Math.abs(xi.omega) };
}

function chartDistance(a: Isometry, b: Isometry): number {
  const p = origin(a);
  const q = origin(b);
  return Math.hypot(p.re - q.re, p.im - q.im);
}

/** A point at 90 % of the inradius toward side 0, and the heading that crosses it. */
function nearSide(name: SurfaceName): { x: number; y: number; theta: number } {
  const s = surfaceOf(name);
  const n = s.sides[0]?.normal ?? [0, 1, 0];
  const len = Math.hypot(n[1], n[2]);
  const dx = len > 0 ? n[1] / len : 1;
  const dy = len > 0 ? n[2] / len : 0;
  const r = 0.9 * chartRadius(s.kappa, s.inradius);
  return { x: r * dx, y: r * dy, theta: Math.atan2(dy, dx) + 0.2 };
}

function setup(name: SurfaceName, role: 'player' | 'spectator', owd: () => number) {
  const sim = new Sim({ surface: name, delayMs: owd });
  const session = new Session({ role, name: 'Ada', dial: sim.server.dial, now: () => sim.clock.now });
  const view = new NetMatchView(session);
  sim.add(session);
  return { sim, session, view };
}

function find(out: readonly ViewEntity[], n: number, id: number): ViewEntity | undefined {
  for (let i = 0; i < n; i++) if (out[i]?.id === id) return out[i];
  return undefined;
}

describe('match view: remote entities', () => {
  for (const name of SURFACES) {
    for (const perturb of [false, true]) {
      it(`${name}: a rock crossing a glued side is drawn continuously${perturb ? ' through re-issued references' : ''}`, () => {
        const jitter = lcg(perturb ? 7 : 3);
        const { sim, session, view } = setup(name, 'spectator', () => 40 + 25 * jitter());
        const speed = dequantizeSpeed(quantizeSpeed(0.45));
        const at = nearSide(name);
        const id = sim.server.addRock(at.x, at.y, at.theta, speed);
        if (perturb) {
          // The rock's velocity turns now and then: its reference is re-issued, the view blends.
          sim.server.afterTick = (tick) => {
            if (tick % 37 === 0) sim.server.turnRock(id, tick % 74 === 0 ? 0.06 : -0.05);
          };
        }
        const out: ViewEntity[] = [];
        let prev: Isometry | null = null;
        let prevMs = 0;
        let frames = 0;
        let crossings = 0;
        let worst = 0;
        sim.onFrame = (now) => {
          const n = view.entities(now, out);
          const e = find(out, n, id);
          if (e === undefined || !view.live) return;
          const pose = { alpha: { ...e.pose.alpha }, beta: { ...e.pose.beta }, parity: e.pose.parity };
          if (prev !== null) {
            const dt = (now - prevMs) / 1000;
            const d = surfaceDistance(name, prev, pose);
            worst = Math.max(worst, d / (speed * dt));
            if (chartDistance(prev, pose) > 0.2 && d < 0.05) crossings++;
            frames++;
          }
          prev = pose;
          prevMs = now;
        };
        sim.advance(7000);
        expect(session.state).toBe('live');
        expect(frames).toBeGreaterThan(350);
        // It went across a side (the chart position jumped, the surface position did not).
        expect(crossings).toBeGreaterThanOrEqual(1);
        // No jump beyond speed·dt (5 % of clock slew; with re-issues the blend adds a little).
        const bound = perturb ? 1.2 : 1.06;
        expect(worst, `worst step ${worst.toFixed(4)} × speed·dt`).toBeLessThanOrEqual(bound);
        if (perturb) expect(sim.server.refs.get(id)?.anchor).toBeGreaterThan(1000);
      });
    }
  }

  // A player's client: 3 snapshot intervals (100 ms); a spectator's: SPECTATOR_BATCH − 1 more,
  // as its snapshots come in batches (SPEC §4.2). Behind the arrival clock, which is the server's
  // less the path's one-way delay (30 ms here, 1.8 ticks).
  for (const [role, ticks] of [
    ['player', 6],
    ['spectator', 6 + 2 * (SPECTATOR_BATCH - 1)],
  ] as const) {
    it(`draws remote entities at arrival time − ${ticks} ticks for a ${role}`, () => {
      const { sim, session, view } = setup('torus', role, () => 30);
      sim.server.addRock(0.1, 0.1, 0, 0.25);
      sim.advance(2000);
      const now = sim.clock.now;
      view.entities(now, []);
      expect(view.delayTicks).toBe(ticks);
      expect(view.displayTick).toBeCloseTo(session.arrivalTime(now) - ticks, 9);
      const oneWayTicks = 30 / (1000 / 60);
      expect(Math.abs(view.displayTick - (sim.server.tick - oneWayTicks - ticks))).toBeLessThan(1.5);
      // The server clock (inputs, prediction) is not moved back by the path.
      expect(Math.abs(session.serverTime(now) - sim.server.tick)).toBeLessThan(1.5);
    });
  }

  // The margin `delayTicks` keeps is for loss and jitter, not for the path's length: at 200 ms
  // round trip with ±10 ms of jitter a snapshot is always there to interpolate to (drawn behind
  // the server clock, the margin was spent on the path and every frame was held).
  for (const oneWayMs of [10, 100, 150]) {
    it(`holds no frame on a ${oneWayMs} ms one-way path with jitter`, () => {
      const jitter = lcg(11);
      const { sim, view } = setup('genus2', 'player', () => oneWayMs + 20 * (jitter() - 0.5));
      sim.server.addRock(0.1, 0.1, 0, 0.25);
      sim.advance(1500);
      const before = view.heldFrames();
      sim.onFrame = (now) => {
        view.entities(now, []);
      };
      sim.advance(5000);
      const after = view.heldFrames();
      const frames = after.frames - before.frames;
      expect(frames).toBeGreaterThan(250);
      expect(after.held - before.held).toBe(0);
    });
  }

  it('draws the truth of a remote rock within the quantization error', () => {
    const { sim, view } = setup('genus2', 'spectator', () => 45);
    const speed = dequantizeSpeed(quantizeSpeed(0.3));
    const id = sim.server.addRock(0.2, -0.1, 2.0, speed);
    sim.advance(3000);
    for (let i = 0; i < 20; i++) {
      sim.advance(37);
      view.entities(sim.clock.now, []);
      const t = Math.floor(view.displayTick) + 3;
      const drawn = view.remotePose(id, t);
      sim.advance(200);
      const truth = sim.server.truth(id, t);
      if (drawn === null || truth === undefined) throw new Error('missing pose');
      expect(surfaceDistance('genus2', drawn, truth)).toBeLessThan(2e-3);
    }
  });

  it('a remote ship changing its buttons is drawn without jumps', () => {
    const { sim, session, view } = setup('elliptic', 'spectator', () => 50);
    // A second client plays the ship; this one watches.
    const pilot = sim.add(new Session({ role: 'player', name: 'Bo', dial: sim.server.dial, now: () => sim.clock.now }));
    const pattern = [4, 5, 4, 0, 6, 2, 4, 1];
    const out: ViewEntity[] = [];
    let prev: Isometry | null = null;
    let worstMove = 0;
    let worstTurn = 0;
    let frames = 0;
    sim.onFrame = (now) => {
      pilot.setButtons(pattern[Math.floor(now / 230) % pattern.length] ?? 0);
      const n = view.entities(now, out);
      const e = out.slice(0, n).find((x) => x.kind === 'ship');
      if (e === undefined || !view.live) return;
      const pose = { alpha: { ...e.pose.alpha }, beta: { ...e.pose.beta }, parity: e.pose.parity };
      if (prev !== null) {
        const dt = 1 / 60;
        const st = bodyStep('elliptic', prev, pose);
        worstMove = Math.max(worstMove, st.dist / (0.8 * dt));
        worstTurn = Math.max(worstTurn, st.turn / (3.5 * dt));
        frames++;
      }
      prev = pose;
    };
    sim.advance(8000);
    expect(session.state).toBe('live');
    expect(frames).toBeGreaterThan(300);
    expect(worstMove, 'move per frame / (speed cap·dt)').toBeLessThan(1.25);
    // A new reference after a button change is blended in from the old prediction, which kept
    // the old buttons for a tick or two: the heading catches up over the 100 ms blend, briefly
    // turning faster than the ship can (bounded by ≈ 1.75× for a 6-tick blend).
    expect(worstTurn, 'turn per frame / (turn rate·dt)').toBeLessThan(2.2);
  });
});

describe('match view: own ship', () => {
  const SCRIPT = [4, 4, 5, 1, 0, 6, 4, 0, 2, 4, 5];

  for (const name of SURFACES) {
    it(`${name}: predicted at 100 ms RTT it matches the server and never jumps`, () => {
      const jitter = lcg(11);
      const { sim, session, view } = setup(name, 'player', () => 45 + 10 * jitter());
      const out: ViewEntity[] = [];
      const shown: { c: number; pose: Isometry }[] = [];
      let prev: Isometry | null = null;
      let worstMove = 0;
      let worstTurn = 0;
      sim.onFrame = (now) => {
        session.setButtons(SCRIPT[Math.floor(now / 300) % SCRIPT.length] ?? 0);
        const n = view.entities(now, out);
        const mine = out.slice(0, n).find((e) => e.kind === 'ship' && e.slot === session.slot);
        if (mine === undefined || now < 2000) return;
        const pose = { alpha: { ...mine.pose.alpha }, beta: { ...mine.pose.beta }, parity: mine.pose.parity };
        expect(view.mirrored()).toBe(pose.parity === 1);
        shown.push({ c: session.clientTime(now), pose });
        if (prev !== null) {
          const dt = 1 / 60;
          const st = bodyStep(name, prev, pose);
          worstMove = Math.max(worstMove, st.dist / (0.8 * dt));
          worstTurn = Math.max(worstTurn, st.turn / (3.5 * dt));
        }
        prev = pose;
      };
      sim.advance(9000);
      sim.onFrame = null;
      sim.advance(500);
      expect(session.state).toBe('live');
      expect(shown.length).toBeGreaterThan(400);
      expect(sim.server.lateInputs).toBe(0);
      const shipId = sim.server.ships.get(session.slot ?? -1)?.id ?? -1;
      let worst = 0;
      const s = surfaceOf(name);
      for (const { c, pose } of shown) {
        const n = Math.floor(c);
        const a = sim.server.truth(shipId, n);
        const b = sim.server.truth(shipId, n + 1);
        if (a === undefined || b === undefined) throw new Error(`no truth at ${n}`);
        const truth = interpolatePose(s, a, b, c - n);
        worst = Math.max(worst, surfaceDistance(name, pose, truth));
      }
      // The drawn own ship is where the server puts it at that tick (quantization of the
      // references, the velocity's 2.4e-4 units/s half-step, over the lead).
      expect(worst, `worst distance to the truth ${worst}`).toBeLessThan(2e-3);
      // Per frame at most the speed cap and the turn rate allow (+ the clock's 5 % slew).
      expect(worstMove, 'move per frame / (speed cap·dt)').toBeLessThan(1.1);
      expect(worstTurn, 'turn per frame / (turn rate·dt)').toBeLessThan(1.1);
    });
  }

  it('after lost inputs the correction is decayed, not snapped, and the prediction converges', () => {
    const { sim, session, view } = setup('torus', 'player', () => 50);
    const out: ViewEntity[] = [];
    let prev: Isometry | null = null;
    let worstStep = 0;
    let worstTurn = 0;
    const errors: number[] = [];
    sim.onFrame = (now) => {
      // Thrust and turn; the server loses the inputs of 250 ms, so it keeps the old buttons.
      session.setButtons(now < 3000 ? 4 : now < 3600 ? 5 : 4);
      const n = view.entities(now, out);
      const mine = out.slice(0, n).find((e) => e.kind === 'ship');
      if (mine === undefined || now < 1500) return;
      const pose = { alpha: { ...mine.pose.alpha }, beta: { ...mine.pose.beta }, parity: mine.pose.parity };
      if (prev !== null) {
        const st = bodyStep('torus', prev, pose);
        worstStep = Math.max(worstStep, st.dist);
        worstTurn = Math.max(worstTurn, st.turn);
      }
      prev = pose;
      const c = session.clientTime(now);
      const p = view.ownPrediction(c);
      if (p !== null) errors.push(bodyStep('torus', p, pose).turn);
    };
    sim.advance(2900);
    sim.server.ignoreInputsUntilMs = sim.clock.now + 250;
    sim.advance(3000);
    expect(session.state).toBe('live');
    expect(sim.server.lateInputs + sim.server.missedTicks).toBeGreaterThan(0);
    // The server turned the ship for fewer ticks than the client predicted: a heading error of
    // several ticks of turning between the drawn pose and the corrected prediction…
    expect(Math.max(...errors), 'largest correction, rad').toBeGreaterThan(0.1);
    // …which the drawn ship took up smoothly: never more than a little past what the ship can
    // do in a frame (the correction decays over ~120 ms) …
    expect(worstStep).toBeLessThan(0.8 / 60 + 2e-3);
    const bound = (3.5 / 60) * 1.1 + 0.01;
    expect(worstTurn, 'turn per frame, rad').toBeLessThan(bound);
    // (a snap would have turned the drawn ship by the whole correction in one frame)
    expect(Math.max(...errors)).toBeGreaterThan(2 * bound);
    // …and the drawn ship converged on the prediction again.
    expect(errors.at(-1) ?? 1).toBeLessThan(1e-6);
  });
});

describe('match view: HUD data', () => {
  it('merges the roster and the table players, scales the shapes, counts spectators', () => {
    const { sim, view } = setup('torus', 'player', () => 20);
    sim.advance(800);
    view.entities(sim.clock.now, []);
    expect(view.mySlot).toBe(0);
    expect(view.surface).toBe('torus');
    expect(view.live).toBe(true);
    expect(view.players()).toEqual([{ slot: 0, name: 'p0', connected: true, score: 0, lives: 3, alive: true }]);
    expect(view.shapes[0]?.[0]).toEqual([1, 0]);
    expect(view.spectators).toBe(0);
    expect(view.rttMs).toBeGreaterThan(35);
  });
});

describe('match view: lifecycle', () => {
  it('stops drawing a removed entity once the display passes its removal', () => {
    const { sim, view } = setup('genus2', 'spectator', () => 40);
    const id = sim.server.addRock(0.1, 0.1, 1, 0.2);
    sim.advance(1500);
    const out: ViewEntity[] = [];
    expect(find(out, view.entities(sim.clock.now, out), id)).toBeDefined();
    sim.server.rocks.delete(id);
    const removedAt = sim.server.tick;
    // Still drawn while the display (100 ms behind) has not reached the removal…
    sim.advance(60);
    expect(find(out, view.entities(sim.clock.now, out), id)).toBeDefined();
    sim.advance(200);
    const n = view.entities(sim.clock.now, out);
    expect(view.displayTick).toBeGreaterThan(removedAt);
    expect(find(out, n, id)).toBeUndefined();
  });

  it('reports the connection state to the UI: reconnecting after a drop, then live again', () => {
    const { sim, session, view } = setup('torus', 'player', () => 30);
    sim.advance(800);
    expect(view.connection(sim.clock.now)).toEqual({ state: 'live', problem: null, attempt: 0, retryInMs: null });
    const conn = sim.server.conns[0];
    if (conn === undefined) throw new Error('no connection');
    sim.server.drop(conn);
    expect(view.connection(sim.clock.now)).toMatchObject({ state: 'reconnecting', problem: { name: 'DROPPED' }, attempt: 1, retryInMs: 250 });
    expect(view.live).toBe(false);
    sim.advance(1000);
    expect(session.state).toBe('live');
    view.entities(sim.clock.now, []);
    expect(view.live).toBe(true);
    // The own ship is drawn again after the rejoin (same slot).
    const out: ViewEntity[] = [];
    const n = view.entities(sim.clock.now, out);
    expect(out.slice(0, n).some((e) => e.kind === 'ship' && e.slot === view.mySlot)).toBe(true);
  });
});
