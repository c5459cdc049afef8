// The HUD's words: kill-feed lines for every kind of death, score pop-ups, the wave banner and
// the respawn countdown.

import { describe, expect, it } from 'vitest';
import { type FeedbackEvent, newFeedbackEvent, resetFeedbackEvent } from '../net/feedback';
import { killLine, playerStatus, respawnLine, scorePopup, waveBanner } from './feed';

function death(slot: number, name: string, bySlot: number, byName: string, acrossEdge: boolean | null): FeedbackEvent {
  const e = resetFeedbackEvent(newFeedbackEvent(), 'death', 100);
  Object.assign(e, { slot, name, bySlot, byName, acrossEdge });
  return e;
}

describe('kill feed', () => {
  it('names the shooter and the victim, and says when the shot crossed a glued edge', () => {
    expect(killLine(death(1, 'ben', 0, 'ann', false), null)).toBe('ann shot ben');
    expect(killLine(death(1, 'ben', 0, 'ann', true), null)).toBe('ann shot ben — across a glued edge');
    expect(killLine(death(1, 'ben', 0, 'ann', null), null)).toBe('ann shot ben');
  });

  it('a rock, a self-inflicted shot, and this viewer as either side', () => {
    expect(killLine(death(2, 'bot 1', -1, '', null), null)).toBe('bot 1 was hit by a rock');
    expect(killLine(death(2, 'bot 1', -1, '', null), 2)).toBe('you were hit by a rock');
    expect(killLine(death(3, 'cy', 3, 'cy', true), null)).toBe('cy shot themselves — across a glued edge');
    expect(killLine(death(1, 'ben', 0, 'ann', false), 0)).toBe('you shot ben');
    expect(killLine(death(1, 'ben', 0, 'ann', false), 1)).toBe('ann shot you');
    expect(killLine(death(4, '', 5, '', false), null)).toBe('player 6 shot player 5');
  });

  it('has no line for other events', () => {
    expect(killLine(resetFeedbackEvent(newFeedbackEvent(), 'explode', 1), null)).toBeNull();
  });
});

describe('pop-ups, banner, countdown', () => {
  it('score pop-ups show the points added, with the name unless they are yours', () => {
    const e = resetFeedbackEvent(newFeedbackEvent(), 'score', 5);
    Object.assign(e, { slot: 1, name: 'ben', points: 20, score: 120 });
    expect(scorePopup(e, null)).toBe('+20 ben');
    expect(scorePopup(e, 1)).toBe('+20');
    e.points = 0;
    expect(scorePopup(e, null)).toBeNull();
  });

  it('the wave banner', () => {
    const e = resetFeedbackEvent(newFeedbackEvent(), 'wave', 5);
    e.wave = 3;
    expect(waveBanner(e)).toBe('Wave 3');
    expect(waveBanner(resetFeedbackEvent(newFeedbackEvent(), 'score', 5))).toBeNull();
  });

  it('the respawn countdown runs from the death tick over the respawn delay', () => {
    expect(respawnLine(true, 2, 100, 90, 120, 60)).toBeNull();
    expect(respawnLine(false, 2, 100, 90, 100, 60)).toBe('Respawning in 1.5 s');
    expect(respawnLine(false, 2, 100, 90, 160, 60)).toBe('Respawning in 0.5 s');
    expect(respawnLine(false, 2, 100, 90, 400, 60)).toBe('Respawning in 0.0 s');
    expect(respawnLine(false, 0, 100, 90, 120, 60)).toBe('Out of lives — watching (C: next ship)');
    expect(respawnLine(false, 1, Number.NaN, 90, 120, 60)).toBe('Respawning…');
  });
});

describe('players line status', () => {
  it('flying, respawning, and out of lives watching until the next round', () => {
    expect(playerStatus(true, 2)).toBe('');
    expect(playerStatus(false, 2)).toBe(' (respawning)');
    expect(playerStatus(false, 0)).toBe(' out — watching');
  });
});
