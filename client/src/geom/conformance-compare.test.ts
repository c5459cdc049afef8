// The vector comparer: the contract's tolerance rules, each with a passing and a failing case.
import { describe, expect, test } from 'vitest';
import { compareAnswers } from './conformance-compare';

const TOL = 1e-12;

describe('compareAnswers', () => {
  test('numbers: |got − want| ≤ tol·max(1, |want|)', () => {
    expect(compareAnswers({ d: 1 + 0.9e-12 }, { d: 1 }, TOL)).toEqual([]);
    expect(compareAnswers({ d: 1 + 1.1e-12 }, { d: 1 }, TOL)).toHaveLength(1);
    expect(compareAnswers({ d: 1e3 + 0.9e-9 }, { d: 1e3 }, TOL)).toEqual([]);
    expect(compareAnswers({ d: 1e3 + 1.1e-9 }, { d: 1e3 }, TOL)).toHaveLength(1);
    expect(compareAnswers({ d: 0.9e-12 }, { d: 0 }, TOL)).toEqual([]);
  });

  test('complex numbers are compared as a whole (modulus of the difference)', () => {
    expect(compareAnswers({ z: [0.7e-12, 0.7e-12] }, { z: [0, 0] }, TOL)).toEqual([]);
    expect(compareAnswers({ z: [0.8e-12, 0.8e-12] }, { z: [0, 0] }, TOL)).toHaveLength(1);
    expect(compareAnswers({ z: [3e3, 4e3 + 4e-9] }, { z: [3e3, 4e3] }, TOL)).toEqual([]);
  });

  test('theta is compared modulo 2π', () => {
    const p = (theta: number) => ({ pose: { a: [0, 0], theta, parity: 0 } });
    expect(compareAnswers(p(-Math.PI), p(Math.PI), TOL)).toEqual([]);
    expect(compareAnswers(p(Math.PI - 1e-13), p(-Math.PI + 1e-13), TOL)).toEqual([]);
    expect(compareAnswers(p(0.5), p(0.5 + 2e-12), TOL)).toHaveLength(1);
  });

  test('parity and exterior must be equal', () => {
    expect(compareAnswers({ z: [0, 0], parity: 1 }, { z: [0, 0], parity: 0 }, TOL)).toHaveLength(1);
    expect(compareAnswers({ c: [0, 0], r: 1, exterior: true }, { c: [0, 0], r: 1, exterior: false }, TOL)).toHaveLength(1);
    expect(compareAnswers({ c: [0, 0], r: 1, exterior: true }, { c: [0, 0], r: 1, exterior: true }, TOL)).toEqual([]);
  });

  test('errors: an expected error needs any error; an unexpected one fails', () => {
    expect(compareAnswers({ error: 'a' }, { error: 'b' }, TOL)).toEqual([]);
    expect(compareAnswers({ d: 1 }, { error: 'b' }, TOL)).toHaveLength(1);
    expect(compareAnswers({ error: 'a' }, { d: 1 }, TOL)).toHaveLength(1);
  });

  test('missing, extra or mistyped keys fail', () => {
    expect(compareAnswers({ d: 1, x: 2 }, { d: 1 }, TOL)).toHaveLength(1);
    expect(compareAnswers({}, { d: 1 }, TOL)).toHaveLength(1);
    expect(compareAnswers({ d: [1, 0] }, { d: 1 }, TOL)).toHaveLength(1);
    expect(compareAnswers({ z: 1 }, { z: [1, 0] }, TOL)).toHaveLength(1);
  });

  test('messages print both values and the difference', () => {
    const [msg] = compareAnswers({ pose: { a: [0, 0], theta: 0.5, parity: 0 } }, { pose: { a: [0, 0], theta: 0.6, parity: 0 } }, TOL);
    expect(msg).toContain('answer.pose.theta');
    expect(msg).toContain('0.5');
    expect(msg).toContain('0.6');
  });
});
