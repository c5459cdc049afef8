/**
 * A match's leaderboard as the lobby's match list shows it: the round's top scores that
 * `GET /api/matches` carries (`leaders`, best first), as one short line and a longer
 * description for the row's title and screen readers. Pure: no DOM.
 */

import type { Leader } from './api';

/** Characters of a name shown in a row (names are up to 24). */
const NAME_CHARS = 12;

function short(name: string): string {
  return name.length > NAME_CHARS ? `${name.slice(0, NAME_CHARS - 1)}…` : name;
}

/** `top: ann 1200 · ben 300`, or '' while nobody scored this round (or an older server). */
export function leadersText(leaders: readonly Leader[] | undefined): string {
  if (leaders === undefined || leaders.length === 0) {
    return '';
  }
  return `top: ${leaders.map((l) => `${short(l.name)} ${l.score}`).join(' · ')}`;
}

/** `round leaders: 1. ann, 1200 points; 2. ben, 300 points`, or `no score yet this round`. */
export function leadersTitle(leaders: readonly Leader[] | undefined): string {
  if (leaders === undefined || leaders.length === 0) {
    return 'no score yet this round';
  }
  return `round leaders: ${leaders.map((l, i) => `${i + 1}. ${l.name}, ${l.score} ${l.score === 1 ? 'point' : 'points'}`).join('; ')}`;
}
