import { afterEach, describe, expect, it, vi } from 'vitest';
import { quickPlay } from './api';
import {
  type HostForm,
  SPECTATOR_DELAY_CHOICES,
  delayBadge,
  delayChoiceText,
  hostRequest,
  privateShareText,
  quickPlaySurface,
  roundLimitsText,
  shareLink,
  spectatorDelayText,
  spectatorWaitText,
} from './host-form';

const form: HostForm = {
  surface: 'genus2',
  maxPlayers: 4,
  lives: 3,
  pvp: false,
  friendlyFire: false,
  rocks: true,
  private: false,
  roundMinutes: 3,
  scoreLimit: 5000,
};

describe('the host form', () => {
  it('sends round limits only for PvP, in seconds', () => {
    expect(hostRequest(form).options).toEqual({ pvp: false, friendly_fire: false, lives: 3, rocks: true, private: false });
    const pvp = hostRequest({ ...form, pvp: true, roundMinutes: 1.5, scoreLimit: 1500, private: true });
    expect(pvp).toEqual({
      surface: 'genus2',
      max_players: 4,
      options: { pvp: true, friendly_fire: false, lives: 3, rocks: true, private: true, round_seconds: 90, score_limit: 1500 },
    });
  });

  it('clamps to what the server accepts and keeps 0 as "no limit"', () => {
    const r = hostRequest({ ...form, pvp: true, maxPlayers: 99, lives: 0, roundMinutes: 500, scoreLimit: -5 });
    expect(r.max_players).toBe(16);
    expect(r.options).toMatchObject({ lives: 1, round_seconds: 3600, score_limit: 0 });
    const none = hostRequest({ ...form, pvp: true, roundMinutes: 0, scoreLimit: 0 });
    expect(none.options).toMatchObject({ round_seconds: 0, score_limit: 0 });
    const nan = hostRequest({ ...form, pvp: true, maxPlayers: Number.NaN, roundMinutes: Number.NaN, scoreLimit: Number.NaN });
    expect(nan.max_players).toBe(8);
    expect(nan.options).toMatchObject({ round_seconds: 180, score_limit: 5000 });
  });

  it('reads the quick-play surface and shares a private match', () => {
    expect(quickPlaySurface('')).toBeNull();
    expect(quickPlaySurface('sphere')).toBeNull();
    expect(quickPlaySurface('elliptic')).toBe('elliptic');
    const created = { id: 'ab12', code: 'K7Q2ZX', join_url: '/?match=ab12&role=player', spectate_url: '', ws_url: '', private: true };
    expect(shareLink('https://arcade.example', created)).toBe('https://arcade.example/?match=ab12&role=player');
    expect(privateShareText(created)).toContain('K7Q2ZX');
  });

  it("describes a PvP match's round limits in the list", () => {
    expect(roundLimitsText({ round_seconds: 180, score_limit: 5000 })).toBe(' (3 min, to 5000)');
    expect(roundLimitsText({ round_seconds: 90, score_limit: 0 })).toBe(' (90 s, no score limit)');
    expect(roundLimitsText({ round_seconds: 0, score_limit: 1500 })).toBe(' (no time limit, to 1500)');
    expect(roundLimitsText({})).toBe('');
  });
});

describe("the host's spectator delay", () => {
  it('is sent when chosen, clamped to 120 s, and left out when none', () => {
    expect(SPECTATOR_DELAY_CHOICES).toEqual([0, 10, 30, 60, 120]);
    expect(hostRequest({ ...form, spectatorDelaySeconds: 0 }).options).not.toHaveProperty('spectator_delay_seconds');
    expect(hostRequest({ ...form, pvp: true, spectatorDelaySeconds: 30 }).options.spectator_delay_seconds).toBe(30);
    expect(hostRequest({ ...form, spectatorDelaySeconds: 10 }).options.spectator_delay_seconds).toBe(10);
    expect(hostRequest({ ...form, spectatorDelaySeconds: 500 }).options.spectator_delay_seconds).toBe(120);
    expect(hostRequest({ ...form, spectatorDelaySeconds: Number.NaN }).options).not.toHaveProperty('spectator_delay_seconds');
  });

  it('reads in the form, the lobby row and the HUD', () => {
    expect(delayChoiceText(0)).toBe('spectators watch live');
    expect(delayChoiceText(60)).toBe('spectators 60 s behind');
    expect(spectatorDelayText({ spectator_delay_seconds: 30 })).toBe(' · spectators 30 s behind');
    expect(spectatorDelayText({ spectator_delay_seconds: 0 })).toBe('');
    expect(spectatorDelayText({})).toBe('');
    expect(delayBadge(30)).toBe('delayed 30 s');
    expect(delayBadge(0)).toBe('');
    expect(spectatorWaitText(30, 12.2)).toBe('Spectators watch 30 s behind: the match starts in 13 s…');
    expect(spectatorWaitText(30, -1)).toBe('Spectators watch 30 s behind: starting…');
  });
});

describe('quick play over HTTP', () => {
  afterEach(() => {
    vi.unstubAllGlobals();
  });

  function stub(status: number, body: unknown): ReturnType<typeof vi.fn> {
    const f = vi.fn(async () => new Response(JSON.stringify(body), { status, headers: { 'content-type': 'application/json' } }));
    vi.stubGlobal('fetch', f);
    return f;
  }

  it('posts the surface (or nothing) and tells hosted from found', async () => {
    const m = { id: 'x', code: 'C0DE00', join_url: '/?match=x&role=player', spectate_url: '', ws_url: '/ws/x' };
    const f = stub(201, m);
    await expect(quickPlay('torus')).resolves.toEqual({ match: m, hosted: true });
    expect(f).toHaveBeenCalledWith('/api/quickplay', expect.objectContaining({ method: 'POST', body: '{"surface":"torus"}' }));
    const g = stub(200, m);
    await expect(quickPlay(null)).resolves.toEqual({ match: m, hosted: false });
    expect(g).toHaveBeenCalledWith('/api/quickplay', expect.objectContaining({ body: '{}' }));
  });

  it("surfaces the server's error text", async () => {
    stub(429, { error: 'too many matches created from your address; wait a little', limit: 'match_creation' });
    await expect(quickPlay(null)).rejects.toThrow('too many matches created');
  });
});
