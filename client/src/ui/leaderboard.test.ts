import { describe, expect, it } from 'vitest';
import { leadersText, leadersTitle } from './leaderboard';

describe('the lobby leaderboard line', () => {
  it('lists the leaders best first as the server sent them', () => {
    const leaders = [
      { name: 'ann', score: 1200 },
      { name: 'bot 2', score: 300 },
      { name: 'ben', score: 20 },
    ];
    expect(leadersText(leaders)).toBe('top: ann 1200 · bot 2 300 · ben 20');
    expect(leadersTitle(leaders)).toBe('round leaders: 1. ann, 1200 points; 2. bot 2, 300 points; 3. ben, 20 points');
  });

  it('is empty while nobody scored, or for a server without leaders', () => {
    expect(leadersText([])).toBe('');
    expect(leadersText(undefined)).toBe('');
    expect(leadersTitle([])).toBe('no score yet this round');
  });

  it('shortens long names in the row but not in the title', () => {
    const long = 'abcdefghijklmnopqrstuvwx';
    expect(leadersText([{ name: long, score: 1 }])).toBe('top: abcdefghijk… 1');
    expect(leadersTitle([{ name: long, score: 1 }])).toBe(`round leaders: 1. ${long}, 1 point`);
  });
});
