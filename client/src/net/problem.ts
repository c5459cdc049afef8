/**
 * Why a session stopped or had to reconnect, as data (`SessionProblem`): the SPEC §5 error and
 * kick codes by name (`CODE_NAMES`, `codeName`) and a one-line text for logs and the UI
 * (`describeProblem`). The session decides which problems are final (`session.ts`).
 */

import {
  ERR_BAD_MESSAGE,
  ERR_BAD_NAME,
  ERR_BAD_TOKEN,
  ERR_FLOOD,
  ERR_JOIN_EXPECTED,
  ERR_MATCH_FULL,
  ERR_NOT_ALLOWED,
  ERR_OVERSIZE,
  ERR_SERVER_FULL,
  ERR_UNKNOWN_MATCH,
  ERR_UNKNOWN_TYPE,
  ERR_VERSION_MISMATCH,
  KICK_MATCH_ENDED,
  KICK_REPLACED,
  KICK_SHUTTING_DOWN,
  KICK_TIMEOUT,
} from 'kappa-proto';

/** Why the session stopped or had to reconnect, as the UI shows it. */
export interface SessionProblem {
  /** `error`/`kick`: a server message; `local`: detected here. */
  readonly source: 'error' | 'kick' | 'local';
  /** The SPEC §5 code (local problems: the closest code, 0 for a plain drop). */
  readonly code: number;
  /** The SPEC §5 name (`MATCH_FULL`, `REPLACED`, …) or a local one (`DROPPED`, `UNREACHABLE`, `SILENT`). */
  readonly name: string;
  readonly text: string;
}

/** Names of the SPEC §5 codes. */
export const CODE_NAMES: Readonly<Record<number, string>> = {
  [ERR_BAD_MESSAGE]: 'BAD_MESSAGE',
  [ERR_UNKNOWN_TYPE]: 'UNKNOWN_TYPE',
  [ERR_VERSION_MISMATCH]: 'VERSION_MISMATCH',
  [ERR_OVERSIZE]: 'OVERSIZE',
  [ERR_NOT_ALLOWED]: 'NOT_ALLOWED',
  [ERR_BAD_TOKEN]: 'BAD_TOKEN',
  [ERR_FLOOD]: 'FLOOD',
  [ERR_MATCH_FULL]: 'MATCH_FULL',
  [ERR_UNKNOWN_MATCH]: 'UNKNOWN_MATCH',
  [ERR_BAD_NAME]: 'BAD_NAME',
  [ERR_SERVER_FULL]: 'SERVER_FULL',
  [ERR_JOIN_EXPECTED]: 'JOIN_EXPECTED',
  [KICK_SHUTTING_DOWN]: 'SHUTTING_DOWN',
  [KICK_MATCH_ENDED]: 'MATCH_ENDED',
  [KICK_REPLACED]: 'REPLACED',
  [KICK_TIMEOUT]: 'TIMEOUT',
};

/** The SPEC §5 name of a code; `CODE_<n>` for an unknown one. */
export function codeName(code: number): string {
  return CODE_NAMES[code] ?? `CODE_${code}`;
}

/** A readable one-line description of a problem (for logs and the UI). */
export function describeProblem(p: SessionProblem): string {
  return p.text === '' ? p.name : `${p.name}: ${p.text}`;
}
