// The conformance script as a process: JSON lines in, one answer per non-blank line out, in
// order, errors answered and the process going on.
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { expect, test } from 'vitest';

const CLIENT_DIR = fileURLToPath(new URL('../..', import.meta.url));
const SCRIPT = fileURLToPath(new URL('./conformance.ts', import.meta.url));

test('conformance script: one answer per non-blank line, in order, errors inline', () => {
  const input = [
    '{"op":"distance","kappa":0,"z1":[0.5,0],"z2":[0,0]}',
    '',
    'garbage',
    '   ',
    '{"op":"reduce_point","surface":"torus","z":[1e9,0]}',
    '{"op":"reduce_pose","surface":"elliptic","p":{"a":[1.02,0],"theta":0,"parity":0}}',
    '{"op":"distance","kappa":0,"z1":[0,0],"z2":[0,1]}\r',
  ].join('\n');
  const run = spawnSync(process.execPath, ['--import', 'tsx', SCRIPT], {
    cwd: CLIENT_DIR,
    input,
    encoding: 'utf8',
    timeout: 30_000,
  });
  expect(run.status, run.stderr).toBe(0);
  const lines = run.stdout.split('\n');
  expect(lines.pop()).toBe(''); // the output ends with a newline
  expect(lines).toHaveLength(5);
  const answers = lines.map((l) => JSON.parse(l) as Record<string, unknown>);
  expect(answers[0]).toEqual({ d: 1 });
  expect(answers[1]).toHaveProperty('error');
  expect(answers[2]).toHaveProperty('error');
  expect(answers[3]).toHaveProperty('pose.parity', 1);
  expect(answers[4]).toEqual({ d: 2 });
}, 40_000);
