/**
 * The query dispatcher of the geometry conformance contract
 * (`shared-proto/GEOMETRY-CONFORMANCE.md`), shared by the JSON-lines script
 * (`conformance.ts`) and the vector replay test. Pure: no I/O.
 *
 * Every field is validated (finite numbers, `[x, y]` pairs, parity 0 | 1, points inside the
 * chart for κ < 0); anything malformed, and any result that is not finite, answers
 * `{"error": "..."}`.
 */

import { type Complex, isFiniteComplex } from './complex';
import { geodesicCircle, midpoint } from './constructions';
import { GeomError } from './errors';
import { type Isometry, type Parity, apply, compose, determinant, inverse, isometry, renormalise } from './isometry';
import { distance, inChart } from './metric';
import { expTwist, log } from './motion';
import { isometryToPose, poseToIsometry } from './pose';
import { type Surface, isSurfaceName, surface } from './surface';

/** A JSON value. */
export type Json = null | boolean | number | string | readonly Json[] | JsonObject;
export interface JsonObject {
  readonly [key: string]: Json;
}

/** A malformed query or an unrepresentable result: becomes `{"error": message}`. */
class QueryError extends Error {}

type Fields = { readonly [key: string]: unknown };

function isFields(v: unknown): v is Fields {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

function field(o: Fields, key: string): unknown {
  if (!Object.prototype.hasOwnProperty.call(o, key)) {
    throw new QueryError(`missing field "${key}"`);
  }
  return o[key];
}

function numberField(o: Fields, key: string): number {
  const v = field(o, key);
  if (typeof v !== 'number') {
    throw new QueryError(`field "${key}" is not a number`);
  }
  if (!Number.isFinite(v)) {
    throw new QueryError(`field "${key}" is not finite`);
  }
  return v;
}

function complexField(o: Fields, key: string): Complex {
  const v = field(o, key);
  if (!Array.isArray(v) || v.length !== 2) {
    throw new QueryError(`field "${key}" is not an [x, y] pair`);
  }
  const [x, y]: readonly unknown[] = v;
  if (typeof x !== 'number' || typeof y !== 'number' || !Number.isFinite(x) || !Number.isFinite(y)) {
    throw new QueryError(`field "${key}" must hold two finite numbers`);
  }
  return { re: x, im: y };
}

function pointField(o: Fields, key: string, kappa: number): Complex {
  const z = complexField(o, key);
  if (!inChart(kappa, z)) {
    throw new QueryError(`field "${key}" is outside the chart (|z|²·(−κ) ≥ 1)`);
  }
  return z;
}

function parityField(o: Fields, key: string): Parity {
  const v = field(o, key);
  if (v === 0 || v === 1) {
    return v;
  }
  throw new QueryError(`field "${key}" must be 0 or 1`);
}

function poseField(o: Fields, key: string, kappa: number): Isometry {
  const v = field(o, key);
  if (!isFields(v)) {
    throw new QueryError(`field "${key}" is not a pose object`);
  }
  try {
    const a = pointField(v, 'a', kappa);
    const theta = numberField(v, 'theta');
    const parity = parityField(v, 'parity');
    return poseToIsometry(kappa, { a, theta, parity });
  } catch (e) {
    throw e instanceof QueryError ? new QueryError(`${key}: ${e.message}`) : e;
  }
}

function kappaField(o: Fields): number {
  return numberField(o, 'kappa');
}

function surfaceField(o: Fields): Surface {
  const v = field(o, 'surface');
  if (typeof v !== 'string') {
    throw new QueryError('field "surface" is not a string');
  }
  if (!isSurfaceName(v)) {
    throw new QueryError(`unknown surface ${JSON.stringify(v)}`);
  }
  return surface(v);
}

function finite(x: number): number {
  if (!Number.isFinite(x)) {
    throw new QueryError('result is not finite');
  }
  return x;
}

function complexJson(z: Complex): Json {
  if (!isFiniteComplex(z)) {
    throw new QueryError('result is not finite (the point at infinity?)');
  }
  return [z.re, z.im];
}

function poseJson(g: Isometry): Json {
  const p = isometryToPose(g);
  if (!isFiniteComplex(p.a)) {
    throw new QueryError("the pose's position is the point at infinity");
  }
  return { a: [p.a.re, p.a.im], theta: finite(p.theta), parity: p.parity };
}

function dispatch(q: Fields): JsonObject {
  const op = field(q, 'op');
  if (typeof op !== 'string') {
    throw new QueryError('field "op" is not a string');
  }
  switch (op) {
    case 'distance': {
      const k = kappaField(q);
      const z1 = pointField(q, 'z1', k);
      const z2 = pointField(q, 'z2', k);
      return { d: finite(distance(k, z1, z2)) };
    }
    case 'compose': {
      const k = kappaField(q);
      const p1 = poseField(q, 'p1', k);
      const p2 = poseField(q, 'p2', k);
      return { pose: poseJson(compose(k, p1, p2)) };
    }
    case 'inverse': {
      const k = kappaField(q);
      return { pose: poseJson(inverse(poseField(q, 'p', k))) };
    }
    case 'apply': {
      const k = kappaField(q);
      const p = poseField(q, 'p', k);
      const z = pointField(q, 'z', k);
      return { z: complexJson(apply(k, p, z)) };
    }
    case 'exp': {
      const k = kappaField(q);
      const omega = numberField(q, 'omega');
      const v = complexField(q, 'v');
      const t = numberField(q, 't');
      const g = expTwist(k, omega, v, t);
      return { alpha: complexJson(g.alpha), beta: complexJson(g.beta) };
    }
    case 'log': {
      const k = kappaField(q);
      const alpha = complexField(q, 'alpha');
      const beta = complexField(q, 'beta');
      const g = isometry(alpha.re, alpha.im, beta.re, beta.im, 0);
      const det = determinant(k, g);
      if (!(det > 0) || !Number.isFinite(det)) {
        throw new QueryError('(alpha, beta) is not an isometry: |α|² + κ|β|² ≤ 0');
      }
      const xi = log(k, renormalise(k, g));
      return { omega: finite(xi.omega), v: complexJson(xi.v) };
    }
    case 'midpoint': {
      const k = kappaField(q);
      const z1 = pointField(q, 'z1', k);
      const z2 = pointField(q, 'z2', k);
      return { m: complexJson(midpoint(k, z1, z2)) };
    }
    case 'circle': {
      const k = kappaField(q);
      const center = pointField(q, 'center', k);
      const radius = numberField(q, 'radius');
      if (radius < 0) {
        throw new QueryError('radius must be ≥ 0');
      }
      const c = geodesicCircle(k, center, radius);
      if (c === null) {
        throw new QueryError('the circle degenerates to a line (D = 0)');
      }
      return { c: complexJson(c.center), r: finite(c.radius), exterior: c.exterior };
    }
    case 'reduce_point': {
      const s = surfaceField(q);
      const z = pointField(q, 'z', s.kappa);
      const r = s.reducePoint(z);
      return { z: complexJson(r.value), parity: r.g.parity };
    }
    case 'reduce_pose': {
      const s = surfaceField(q);
      const p = poseField(q, 'p', s.kappa);
      return { pose: poseJson(s.reducePose(p).value) };
    }
    case 'surface_distance': {
      const s = surfaceField(q);
      const z1 = pointField(q, 'z1', s.kappa);
      const z2 = pointField(q, 'z2', s.kappa);
      return { d: finite(s.distance(z1, z2)) };
    }
    default:
      throw new QueryError(`unknown op ${JSON.stringify(op)}`);
  }
}

/**
 * Answer one parsed query. Never throws: malformed queries, unrepresentable results, kernel
 * errors (too many reduction steps) and — contained, so that one bad line cannot end the
 * process — unexpected exceptions all become `{"error": ...}`.
 */
export function answer(query: unknown): JsonObject {
  try {
    if (!isFields(query)) {
      throw new QueryError('query is not a JSON object');
    }
    return dispatch(query);
  } catch (e) {
    if (e instanceof QueryError || e instanceof GeomError) {
      return { error: e.message };
    }
    return { error: `internal error: ${e instanceof Error ? e.message : String(e)}` };
  }
}

/**
 * Whether some `"parity"` key in the JSON text has a number literal other than `0` or `1`
 * (`1.0`, `1e0`, `-0`). `JSON.parse` turns `1.0` into 1, but the contract's parity is the
 * integer 0 or 1 (the Rust side rejects `1.0`), so the line is checked on its text. The scan
 * skips over string contents, so only real keys count.
 */
function hasNonIntegerParity(line: string): boolean {
  const n = line.length;
  let i = 0;
  while (i < n) {
    if (line[i] !== '"') {
      i++;
      continue;
    }
    // a string token: find its end, honouring escapes
    const start = i;
    i++;
    while (i < n && line[i] !== '"') {
      i += line[i] === '\\' ? 2 : 1;
    }
    i++;
    const token = line.slice(start, i);
    const isParity = token === '"parity"' || (token.includes('\\') && safeParse(token) === 'parity');
    if (!isParity) {
      continue;
    }
    let j = i;
    while (j < n && /\s/.test(line[j] as string)) j++;
    if (line[j] !== ':') {
      continue; // a string value, not a key
    }
    j++;
    while (j < n && /\s/.test(line[j] as string)) j++;
    let k = j;
    while (k < n && /[-+0-9.eE]/.test(line[k] as string)) k++;
    const literal = line.slice(j, k);
    if (literal !== '' && literal !== '0' && literal !== '1') {
      return true;
    }
  }
  return false;
}

function safeParse(token: string): unknown {
  try {
    return JSON.parse(token);
  } catch {
    return undefined;
  }
}

/**
 * Answer one input line: `null` for a blank line (no answer), otherwise the JSON text of the
 * answer (one line, no newline).
 */
export function answerLine(line: string): string | null {
  if (line.trim() === '') {
    return null;
  }
  let query: unknown;
  try {
    query = JSON.parse(line);
  } catch (e) {
    return JSON.stringify({ error: `not JSON: ${e instanceof Error ? e.message : String(e)}` });
  }
  if (hasNonIntegerParity(line)) {
    return JSON.stringify({ error: 'field "parity" must be the integer 0 or 1' });
  }
  return JSON.stringify(answer(query));
}
