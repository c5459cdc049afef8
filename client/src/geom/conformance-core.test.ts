// The conformance dispatcher: answer shapes, agreement with the kernel, and one error case per
// validation rule of GEOMETRY-CONFORMANCE.md.
import { describe, expect, test } from 'vitest';
import { compareAnswers } from './conformance-compare';
import { type Json, type JsonObject, answer, answerLine } from './conformance-core';

const pose = (a: [number, number], theta: number, parity: number): Json => ({ a, theta, parity });

function ok(q: Json): JsonObject {
  const a = answer(q);
  if ('error' in a) {
    throw new Error(`unexpected error for ${JSON.stringify(q)}: ${JSON.stringify(a)}`);
  }
  return a;
}

function expectAnswer(q: Json, want: Json, tol = 1e-13): void {
  const diffs = compareAnswers(ok(q), want, tol);
  expect(diffs).toEqual([]);
}

describe('answers', () => {
  test('distance, compose, inverse, apply', () => {
    expectAnswer({ op: 'distance', kappa: -1, z1: [0.3, 0.2], z2: [-0.1, 0.5] }, { d: 1.17715314696803 });
    expectAnswer(
      { op: 'compose', kappa: 1, p1: pose([0.2, 0.1], 0.5, 0), p2: pose([-0.3, 0.4], -1.2, 0) },
      { pose: pose([-0.259897534644786, 0.26591749245396], -0.537884701087277, 0) },
    );
    // the inverse pose (−a e^{−iθ}, −θ) for parity 0
    const a = [0.2, 0.1] as const;
    const th = 0.5;
    const inv: [number, number] = [
      -(a[0] * Math.cos(th) + a[1] * Math.sin(th)),
      -(a[1] * Math.cos(th) - a[0] * Math.sin(th)),
    ];
    expectAnswer({ op: 'inverse', kappa: -1, p: pose([a[0], a[1]], th, 0) }, { pose: pose(inv, -th, 0) });
    expectAnswer({ op: 'apply', kappa: 0, p: pose([1, 2], Math.PI / 2, 0), z: [1, 0] }, { z: [1, 3] });
    // parity 1: z ↦ M(z̄)
    expectAnswer({ op: 'apply', kappa: 0, p: pose([0, 0], 0, 1), z: [1, 2] }, { z: [1, -2] });
  });

  test('compose follows the parity rule: a mirror twice is the identity', () => {
    expectAnswer({ op: 'compose', kappa: -1, p1: pose([0, 0], 1, 1), p2: pose([0, 0], 1, 1) }, { pose: pose([0, 0], 0, 0) });
  });

  test('exp, log (renormalised first), midpoint, circle', () => {
    expectAnswer(
      { op: 'exp', kappa: -1, omega: 0.7, v: [1.3, 0.2], t: 2 },
      { alpha: [1.68677420732793, 0.853905421307863], beta: [1.58582435385746, 0.243972977516532] },
    );
    // log of 3·(α, β) is the log of (α, β)
    expectAnswer(
      { op: 'log', kappa: 0, alpha: [3 * 0.764842187284488, 3 * 0.644217687237691], beta: [3 * 1.19640427629857, 3 * 0.184062196353626] },
      { omega: 1.4, v: [2.6, 0.4] },
    );
    expectAnswer({ op: 'midpoint', kappa: 1, z1: [0, 0], z2: [0.5, 0.5] }, { m: [0.224744871391589, 0.224744871391589] });
    expectAnswer(
      { op: 'circle', kappa: -1, center: [0.4, 0.1], radius: 0.5 },
      { c: [0.379879754084861, 0.0949699385212153], r: 0.205376814874706, exterior: false },
    );
    // κ > 0, a disk containing ∞ (O far out): exterior, with a positive chart radius
    const ext = ok({ op: 'circle', kappa: 1, center: [3, 0], radius: 1 });
    expect(ext['exterior']).toBe(true);
    expect(ext['r']).toBeGreaterThan(0);
    // radius 0 is allowed: the chart circle of a point
    expectAnswer({ op: 'circle', kappa: 0, center: [0.1, 0.2], radius: 0 }, { c: [0.1, 0.2], r: 0, exterior: false });
  });

  test('surface queries', () => {
    expectAnswer({ op: 'reduce_point', surface: 'genus2', z: [0.9, 0.3] }, { z: [0.158776069481374, 0.476328208444111], parity: 0 });
    expectAnswer({ op: 'reduce_point', surface: 'elliptic', z: [0, 2] }, { z: [0, -0.5], parity: 1 });
    expectAnswer({ op: 'reduce_pose', surface: 'elliptic', p: pose([1.02, 0], 0, 0) }, { pose: pose([-1 / 1.02, 0], 0, 1) });
    expectAnswer({ op: 'reduce_pose', surface: 'torus', p: pose([1, 0], 3, 0) }, { pose: pose([1 - 2 * 2 ** -0.75, 0], 3, 0) });
    expectAnswer({ op: 'surface_distance', surface: 'elliptic', z1: [0, 0], z2: [0, 0] }, { d: 0 });
    expectAnswer({ op: 'surface_distance', surface: 'torus', z1: [0.5, 0], z2: [-0.5, 0] }, { d: 2 * (2 * 2 ** -0.75 - 1) }, 1e-14);
  });

  test('theta is answered in (−π, π]', () => {
    const a = ok({ op: 'compose', kappa: 0, p1: pose([0, 0], 3, 0), p2: pose([0, 0], 3, 0) });
    const p = a['pose'] as JsonObject;
    expect(p['theta']).toBeCloseTo(6 - 2 * Math.PI, 14);
    const b = ok({ op: 'inverse', kappa: 0, p: pose([0, 0], -Math.PI, 0) });
    expect((b['pose'] as JsonObject)['theta']).toBe(Math.PI);
  });
});

describe('errors (one per rule), and the process goes on', () => {
  const P = pose([0.1, 0.2], 0.3, 0);
  const cases: readonly (readonly [string, Json])[] = [
    ['not an object', [1, 2]],
    ['null', null],
    ['missing op', { kappa: 0, z1: [0, 0], z2: [0, 0] }],
    ['op not a string', { op: 3 }],
    ['unknown op', { op: 'nope' }],
    ['missing kappa', { op: 'distance', z1: [0, 0], z2: [0, 0] }],
    ['kappa a string', { op: 'distance', kappa: '1', z1: [0, 0], z2: [0, 0] }],
    ['point of length 1', { op: 'distance', kappa: 0, z1: [0], z2: [0, 0] }],
    ['point of length 3', { op: 'distance', kappa: 0, z1: [0, 0, 0], z2: [0, 0] }],
    ['point with a string', { op: 'distance', kappa: 0, z1: [0, 'a'], z2: [0, 0] }],
    ['point null', { op: 'distance', kappa: 0, z1: null, z2: [0, 0] }],
    ['point outside the chart (κ < 0)', { op: 'distance', kappa: -1, z1: [1, 0], z2: [0, 0] }],
    ['point outside the chart (κ = −2.5)', { op: 'midpoint', kappa: -2.5, z1: [0.7, 0], z2: [0, 0] }],
    ['pose not an object', { op: 'inverse', kappa: 0, p: [0, 0] }],
    ['pose missing theta', { op: 'inverse', kappa: 0, p: { a: [0, 0], parity: 0 } }],
    ['pose parity 2', { op: 'inverse', kappa: 0, p: pose([0, 0], 0, 2) }],
    ['pose parity as string', { op: 'inverse', kappa: 0, p: { a: [0, 0], theta: 0, parity: '0' } }],
    ['pose parity as boolean', { op: 'inverse', kappa: 0, p: { a: [0, 0], theta: 0, parity: true } }],
    ['pose position outside the chart', { op: 'compose', kappa: -1, p1: pose([0, 1.5], 0, 0), p2: P }],
    ['exp missing t', { op: 'exp', kappa: 0, omega: 1, v: [1, 0] }],
    ['log of a non-isometry', { op: 'log', kappa: -1, alpha: [0, 0], beta: [1, 0] }],
    ['log of zero', { op: 'log', kappa: 1, alpha: [0, 0], beta: [0, 0] }],
    ['negative radius', { op: 'circle', kappa: 1, center: [0, 0], radius: -0.1 }],
    ['circle that is a line (D = 0)', { op: 'circle', kappa: 2 ** -60, center: [2 ** 60, 0], radius: 2 }],
    ['apply to ∞ (κ > 0)', { op: 'apply', kappa: 1, p: pose([1, 0], 0, 0), z: [1, 0] }],
    ['antipodal midpoint (κ > 0)', { op: 'midpoint', kappa: 1, z1: [1, 0], z2: [-1, 0] }],
    ['unknown surface', { op: 'reduce_point', surface: 'klein-bottle', z: [0, 0] }],
    ['surface not a string', { op: 'reduce_point', surface: 1, z: [0, 0] }],
    ['genus-2 point outside the disk', { op: 'reduce_point', surface: 'genus2', z: [1, 0] }],
    ['too many reduction steps', { op: 'reduce_point', surface: 'torus', z: [1e6, 0] }],
    ['too many pose reduction steps', { op: 'reduce_pose', surface: 'torus', p: pose([0, 1e6], 0, 0) }],
    ['surface distance of an unreducible point', { op: 'surface_distance', surface: 'torus', z1: [0, 0], z2: [-1e7, 3] }],
  ];
  test.each(cases)('%s', (_name, q) => {
    const a = answer(q);
    expect(typeof a['error']).toBe('string');
    expect(Object.keys(a)).toEqual(['error']);
  });

  test('lines: not JSON, overflow to ∞, blank lines, one line per answer', () => {
    expect(JSON.parse(answerLine('{"op":') ?? 'null')).toHaveProperty('error');
    expect(JSON.parse(answerLine('{"op":"distance","kappa":1e400,"z1":[0,0],"z2":[0,0]}') ?? 'null')).toHaveProperty('error');
    expect(JSON.parse(answerLine('{"op":"distance","kappa":0,"z1":[-1e999,0],"z2":[0,0]}') ?? 'null')).toHaveProperty('error');
    expect(answerLine('')).toBeNull();
    expect(answerLine('   \t ')).toBeNull();
    const line = answerLine('{"op":"distance","kappa":0,"z1":[0.5,0],"z2":[0,0]}');
    expect(line).toBe('{"d":1}');
    expect(answerLine('{"op":"nope"}')).not.toContain('\n');
  });

  test('parity must be the integer literal 0 or 1 (1.0, 1e0, -0 are errors, as for the Rust side)', () => {
    const line = (parity: string) =>
      `{"op":"inverse","kappa":0,"p":{"a":[0.1,0],"theta":0,"parity":${parity}}}`;
    for (const bad of ['1.0', '0.0', '1e0', '-0', '2', '0.5']) {
      expect(JSON.parse(answerLine(line(bad)) ?? 'null'), bad).toHaveProperty('error');
    }
    for (const good of ['0', '1', ' 1 ']) {
      expect(JSON.parse(answerLine(line(good)) ?? 'null'), good).toHaveProperty('pose');
    }
    // an escaped key is the same key; the text inside a string value is not a key
    expect(JSON.parse(answerLine('{"op":"inverse","kappa":0,"p":{"a":[0,0],"theta":0,"par\\u0069ty":1.0}}') ?? 'null')).toHaveProperty('error');
    const note = '{"op":"distance","kappa":0,"z1":[0.5,0],"z2":[0,0],"note":"\\"parity\\":1.0"}';
    expect(JSON.parse(answerLine(note) ?? 'null')).toEqual({ d: 1 });
  });

  test('extra fields are ignored', () => {
    expectAnswer({ op: 'distance', kappa: 0, z1: [0.5, 0], z2: [0, 0], note: 'hi' }, { d: 1 });
  });
});
