/**
 * The lobby: name entry, the live list of matches (polled), host a match, join by link or code.
 * Joining navigates to the match's shareable URL, which opens the match screen.
 */

import { SURFACE_NAMES, type SurfaceName } from '../geom/surface';
import { type MatchSummary, getMatch, hostMatch, listMatches } from './api';
import { formatUrl, parseJoinInput, type Role } from './url';
import { el as h } from './dom';

const NAME_KEY = 'kappa.name';
const POLL_MS = 2000;

const SURFACE_TEXT: Readonly<Record<SurfaceName, string>> = {
  torus: 'flat torus (κ = 0): opposite edges of a square glued',
  elliptic: 'elliptic plane RP² (κ = +1): antipodal rim points glued — what crosses comes back mirrored',
  genus2: 'genus-2 surface (κ = −1): an octagon with 45° corners, opposite edges glued',
};

export function savedName(): string {
  try {
    return localStorage.getItem(NAME_KEY) ?? '';
  } catch {
    return '';
  }
}


export class Lobby {
  readonly root: HTMLElement;
  private readonly list: HTMLElement;
  private readonly message: HTMLElement;
  private readonly nameInput: HTMLInputElement;
  private timer: number | undefined;

  constructor(parent: HTMLElement, private readonly go: (url: string) => void) {
    this.nameInput = h('input', { id: 'name', maxlength: '24', placeholder: 'your name', autocomplete: 'nickname' });
    this.nameInput.value = savedName();
    this.nameInput.addEventListener('change', () => {
      try {
        localStorage.setItem(NAME_KEY, this.nameInput.value.trim());
      } catch {
        // private mode: the name is not remembered
      }
    });
    const surface = h('select', { id: 'host-surface' }, ...SURFACE_NAMES.map((s) => h('option', { value: s }, SURFACE_TEXT[s])));
    const maxPlayers = h('input', { id: 'host-max', type: 'number', min: '1', max: '16', value: '8' });
    const lives = h('input', { id: 'host-lives', type: 'number', min: '1', max: '9', value: '3' });
    const pvp = h('input', { id: 'host-pvp', type: 'checkbox' });
    const ff = h('input', { id: 'host-ff', type: 'checkbox' });
    const rocks = h('input', { id: 'host-rocks', type: 'checkbox', checked: '' });
    const host = h('button', { id: 'host', class: 'primary' }, 'Host a match');
    host.addEventListener('click', () => {
      void this.host(surface.value as SurfaceName, Number(maxPlayers.value), Number(lives.value), pvp.checked, ff.checked, rocks.checked);
    });
    const joinInput = h('input', { id: 'join-code', placeholder: 'join code or link' });
    const join = h('button', { id: 'join' }, 'Join');
    const watch = h('button', { id: 'watch' }, 'Spectate');
    const joinBy = (role: Role): void => {
      void this.joinBy(joinInput.value, role);
    };
    join.addEventListener('click', () => joinBy('player'));
    watch.addEventListener('click', () => joinBy('spectator'));
    this.list = h('div', { id: 'match-list', class: 'match-list' }, 'Loading matches…');
    this.message = h('div', { class: 'message', id: 'lobby-message' });
    const demo = h('div', { class: 'demo-links' }, 'Offline: ', ...SURFACE_NAMES.map((s) => h('a', { href: formatUrl({ demo: s, camera: 'follow' }) }, `fly on the ${s}`)), ' (no server needed)');
    this.root = h(
      'div',
      { class: 'lobby', id: 'lobby' },
      h('h1', {}, 'Kappa Arcade'),
      h('p', { class: 'tagline' }, 'Asteroids on closed surfaces of curvature κ = −1, 0, +1 — and watch any match in any κ.'),
      h('div', { class: 'row' }, h('label', { for: 'name' }, 'Name'), this.nameInput),
      h(
        'fieldset',
        {},
        h('legend', {}, 'Host'),
        h('div', { class: 'row' }, surface),
        h('div', { class: 'row' }, h('label', {}, 'players ', maxPlayers), h('label', {}, 'lives ', lives), h('label', {}, pvp, ' PvP'), h('label', {}, ff, ' friendly fire'), h('label', {}, rocks, ' rocks')),
        h('div', { class: 'row' }, host),
      ),
      h('fieldset', {}, h('legend', {}, 'Join'), h('div', { class: 'row' }, joinInput, join, watch)),
      h('fieldset', {}, h('legend', {}, 'Live matches'), this.list),
      this.message,
      demo,
    );
    parent.append(this.root);
    void this.poll();
  }

  private name(): string {
    const n = this.nameInput.value.trim();
    return n === '' ? 'player' : n.slice(0, 24);
  }

  private say(text: string): void {
    this.message.textContent = text;
  }

  private async poll(): Promise<void> {
    try {
      this.render(await listMatches());
    } catch (e) {
      this.list.textContent = `No server here (${e instanceof Error ? e.message : String(e)}) — try the offline demo below.`;
    }
    this.timer = window.setTimeout(() => void this.poll(), POLL_MS);
  }

  private render(matches: readonly MatchSummary[]): void {
    if (matches.length === 0) {
      this.list.textContent = 'No match running — host one.';
      return;
    }
    this.list.replaceChildren(
      ...matches.map((m) => {
        const join = h('button', { class: 'join-match', 'data-id': m.id }, 'Join');
        join.addEventListener('click', () => this.go(formatUrl({ match: m.id, role: 'player', name: this.name() })));
        const watch = h('button', { class: 'watch-match', 'data-id': m.id }, 'Spectate');
        watch.addEventListener('click', () => this.go(formatUrl({ match: m.id, role: 'spectator', name: this.name() })));
        return h(
          'div',
          { class: 'match', 'data-id': m.id },
          h('span', { class: 'surface' }, m.surface),
          h('span', { class: 'code' }, m.code),
          h('span', {}, `${m.players}/${m.max_players} players · ${m.spectators} watching · ${m.age_seconds}s${m.pvp ? ' · PvP' : ''}`),
          join,
          watch,
        );
      }),
    );
  }

  private async host(surface: SurfaceName, maxPlayers: number, lives: number, pvp: boolean, friendlyFire: boolean, rocks: boolean): Promise<void> {
    this.say('Hosting…');
    try {
      const created = await hostMatch({
        surface,
        max_players: Math.max(1, Math.min(16, Math.round(maxPlayers) || 8)),
        options: { pvp, friendly_fire: friendlyFire, lives: Math.max(1, Math.min(9, Math.round(lives) || 3)), rocks },
      });
      this.say(`Match ${created.code} hosted.`);
      this.go(formatUrl({ match: created.id, role: 'player', name: this.name() }));
    } catch (e) {
      this.say(`Could not host: ${e instanceof Error ? e.message : String(e)}`);
    }
  }

  private async joinBy(text: string, role: Role): Promise<void> {
    const key = parseJoinInput(text);
    if (key === null) {
      this.say('Paste a join code or a match link.');
      return;
    }
    try {
      const m = await getMatch(key);
      this.go(formatUrl({ match: m.id, role, name: this.name() }));
    } catch (e) {
      this.say(`No such match: ${e instanceof Error ? e.message : String(e)}`);
    }
  }

  dispose(): void {
    window.clearTimeout(this.timer);
    this.root.remove();
  }
}
