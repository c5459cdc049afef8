import { describe, expect, it } from 'vitest';
import { buttonsFromGamepad, buttonsFromKeys } from './input';
import { formatUrl, geometryLabel, parseJoinInput, parseUrl, replayTime, shownKappa } from './url';

describe('shareable URLs', () => {
  it('parses a match link with a view', () => {
    const s = parseUrl('?match=abc123&role=spectator&view=split&kappa=-0.4&cam=follow&proj=0.2&overlays=1');
    expect(s).toMatchObject({ match: 'abc123', role: 'spectator', view: 'split', kappa: -0.4, camera: 'follow', projection: 0.2, overlays: true });
  });

  it('ignores malformed values and clamps numbers', () => {
    const s = parseUrl('?match=../x&role=admin&view=sphere&kappa=7&proj=nan');
    expect(s).toMatchObject({ match: null, role: 'player', view: null, kappa: 1, projection: null });
  });

  it('round-trips', () => {
    const url = formatUrl({ match: 'm1', role: 'spectator', view: 'genus2', camera: 'domain', name: 'eve' });
    expect(url).toBe('/?match=m1&role=spectator&view=genus2&cam=domain&name=eve');
    expect(parseUrl(url.slice(1))).toMatchObject({ match: 'm1', role: 'spectator', view: 'genus2', name: 'eve' });
    expect(formatUrl({})).toBe('/');
  });

  it('a replay link carries its id or file URL and the moment, in ticks or seconds', () => {
    expect(parseUrl('?replay=m1-genus2-7&t=900&view=split')).toMatchObject({ replay: 'm1-genus2-7', t: 900, view: 'split' });
    expect(parseUrl('?replay_url=/x.kreplay&t=12.5s')).toMatchObject({ replay: null, replayUrl: '/x.kreplay', t: 750 });
    expect(parseUrl('?replay=../etc&t=-3')).toMatchObject({ replay: null, t: null });
    expect(replayTime('10s')).toBe(600);
    expect(replayTime('abc')).toBeNull();
    const url = formatUrl({ replay: 'r1', t: 120.4, view: 'torus' });
    expect(url).toBe('/?replay=r1&t=120&view=torus');
    expect(parseUrl(url.slice(1))).toMatchObject({ replay: 'r1', t: 120, view: 'torus' });
  });

  it('the shown κ: explicit κ, else the named view, else the sim surface', () => {
    expect(shownKappa(parseUrl('?kappa=0.3&view=torus'), 'genus2')).toBe(0.3);
    expect(shownKappa(parseUrl('?view=elliptic'), 'genus2')).toBe(1);
    expect(shownKappa(parseUrl(''), 'genus2')).toBe(-1);
  });

  it('the join box takes codes and links', () => {
    expect(parseJoinInput(' K7QX ')).toBe('K7QX');
    expect(parseJoinInput('http://h:8080/?match=abc&role=player')).toBe('abc');
    expect(parseJoinInput('no spaces please')).toBeNull();
  });

  it('labels say which geometry', () => {
    expect(geometryLabel(-1)).toMatch(/hyperbolic/);
    expect(geometryLabel(0.25)).toMatch(/morph, wraps as the torus/);
  });
});

describe('input', () => {
  it('keys and gamepads map to the protocol bits', () => {
    expect(buttonsFromKeys(new Set(['ArrowLeft', 'KeyW', 'Space']))).toBe(1 | 4 | 8);
    expect(buttonsFromKeys(new Set(['KeyD', 'KeyQ']))).toBe(2);
    expect(buttonsFromGamepad([-0.9, -0.8], [true])).toBe(1 | 4 | 8);
    expect(buttonsFromGamepad([0, 0], [])).toBe(0);
  });
});
