/**
 * Cross-process geometry conformance (shared-proto/GEOMETRY-CONFORMANCE.md): feeds every case of
 * shared-proto/vectors/geometry.json, one per line and with blank lines between, to the Rust
 * process and to the TypeScript process, and checks that each answers every non-blank line, in
 * order, within the contract's tolerance of the file.
 *
 * Run with `make conformance` (it builds the Rust binary first).
 */

import { spawn } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { compareAnswers } from '../../client/src/geom/conformance-compare';
import type { Json } from '../../client/src/geom/conformance-core';

const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');

interface Case {
  readonly query?: Json;
  readonly raw?: string;
  readonly answer: Json;
}

const file = JSON.parse(readFileSync(join(root, 'shared-proto/vectors/geometry.json'), 'utf8')) as {
  tolerance: number;
  cases: Case[];
};
const lines = file.cases.map((c) => (c.raw !== undefined ? c.raw : JSON.stringify(c.query)));
// Blank lines get no answer; interleave some to check that both skip them.
const input = lines.map((l, i) => (i % 7 === 0 ? `\n${l}` : l)).join('\n') + '\n';

function run(name: string, cmd: string, args: string[]): Promise<string[]> {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { cwd: root, stdio: ['pipe', 'pipe', 'inherit'] });
    let out = '';
    child.stdout.setEncoding('utf8');
    child.stdout.on('data', (d: string) => (out += d));
    child.on('error', reject);
    child.on('close', (code) => {
      if (code !== 0) reject(new Error(`${name} exited with ${String(code)}`));
      else resolve(out.split('\n').filter((l) => l.length > 0));
    });
    child.stdin.end(input);
  });
}

const implementations: [string, string, string[]][] = [
  ['rust', join(process.env['CARGO_TARGET_DIR'] ?? join(root, 'target'), 'release/kappa-geom-conformance'), []],
  ['typescript', 'npm', ['run', '--silent', 'conformance', '-w', 'client']],
];

let failed = 0;
let passed = 0;
for (const [name, cmd, args] of implementations) {
  const answers = await run(name, cmd, args);
  if (answers.length !== file.cases.length) {
    console.error(`${name}: ${answers.length} answers for ${file.cases.length} queries`);
    failed++;
    continue;
  }
  const problems: string[] = [];
  file.cases.forEach((c, i) => {
    const got = JSON.parse(answers[i] ?? 'null') as Json;
    for (const p of compareAnswers(got, c.answer, file.tolerance)) problems.push(`case ${i}: ${p}`);
  });
  if (problems.length > 0) {
    console.error(`${name}: ${problems.length} mismatches\n${problems.slice(0, 20).join('\n')}`);
    failed++;
  } else {
    console.log(`${name}: ${answers.length} answers match the vector file`);
    passed++;
  }
}
console.log(`conformance: ${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
