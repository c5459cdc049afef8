// The results table's words: the title (winner, reason, this viewer), a row's cells (accuracy,
// rocks by size, time alive, crossings with the mirrored ones apart) and the countdown.

import { describe, expect, it } from 'vitest';
import type { RoundStats } from 'kappa-proto';
import { RESULTS_COLUMNS, nextRoundLine, resultsCells, resultsTitle } from './results';

const STATS: RoundStats = {
  score: 1250,
  rocks: [3, 5, 8],
  kills: 2,
  deaths: 1,
  shots: 140,
  hits: 18,
  ticksAlive: 5430,
  crossings: 12,
  mirroredCrossings: 4,
};

describe('results table', () => {
  it('titles the round with its winner and why it ended', () => {
    expect(resultsTitle(3, 'lastAlive', 1, 'ben', null)).toBe('Round 3 over — ben wins (last one flying)');
    expect(resultsTitle(3, 'scoreLimit', 1, 'ben', 1)).toBe('Round 3 over — you win (score limit)');
    expect(resultsTitle(1, 'allOut', 4, '', 0)).toBe('Round 1 over — player 5 wins (everyone is out)');
    expect(resultsTitle(2, 'timeLimit', -1, '', null)).toBe('Round 2 over — time is up');
  });

  it('writes one cell per column: accuracy, rocks by size, time alive, crossings and mirrored ones apart', () => {
    const cells = resultsCells(1, 'ann', 0, STATS, 60);
    expect(cells).toHaveLength(RESULTS_COLUMNS.length);
    expect(cells).toEqual(['1', 'ann', '1250', '2', '1', '13 %', '16 (3 L · 5 M · 8 S)', '1:30', '12', '4']);
  });

  it('has no accuracy before the first shot, and names a nameless player by slot', () => {
    const idle = { ...STATS, shots: 0, hits: 0, rocks: [0, 0, 0] as const, ticksAlive: 59 };
    expect(resultsCells(2, '', 6, idle, 60)).toEqual(['2', 'player 7', '1250', '2', '1', '—', '0', '0:00', '12', '4']);
  });

  it('counts the next round down in whole seconds from the end tick', () => {
    expect(nextRoundLine(600, 300, 600, 60)).toBe('next round in 5 s');
    expect(nextRoundLine(600, 300, 661, 60)).toBe('next round in 4 s');
    expect(nextRoundLine(600, 300, 899, 60)).toBe('next round in 1 s');
    expect(nextRoundLine(600, 300, 900, 60)).toBe('next round starting…');
    expect(nextRoundLine(600, 300, Number.NaN, 60)).toBe('next round in 5 s');
  });
});
