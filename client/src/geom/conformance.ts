/**
 * The TypeScript side of the geometry conformance contract (shared-proto/GEOMETRY-CONFORMANCE.md):
 * JSON-lines queries on stdin, exactly one JSON answer per non-blank line on stdout, in order.
 * Malformed lines answer `{"error": "..."}` and the process goes on.
 *
 * Run with (from the repository root)
 *
 *     echo '{"op":"distance","kappa":-1,"z1":[0.3,0.2],"z2":[-0.1,0.5]}' | npm run --silent conformance -w client
 */

import { createInterface } from 'node:readline';
import { answerLine } from './conformance-core';

// A reader that closes the pipe early (`| head`) ends the process quietly instead of crashing.
process.stdout.on('error', (e: NodeJS.ErrnoException) => {
  if (e.code === 'EPIPE') {
    process.exit(0);
  }
  throw e;
});

const lines = createInterface({ input: process.stdin, crlfDelay: Infinity, terminal: false });
lines.on('line', (line) => {
  const out = answerLine(line);
  if (out !== null) {
    // stdout to a pipe or file is synchronous on Linux: each answer is flushed as it is written.
    process.stdout.write(`${out}\n`);
  }
});
