/**
 * The lobby: name entry, "Play now" (quick play), the live list of matches (polled; each row
 * with its round's leaders, leaderboard.ts), host a
 * match (public or private, PvP round limits, a spectator delay), join by link or code. Joining navigates to the
 * match's shareable URL, which opens the match screen; hosting a private match first shows its
 * code and link to share. The form → request logic is pure, in host-form.ts. The recent replays
 * next to the live matches are their own section, replay-list.ts.
 */

import { SURFACE_NAMES, type SurfaceName } from '../geom/surface';
import { type Created, type MatchSummary, getMatch, hostMatch, listMatches, quickPlay } from './api';
import {
  DEFAULT_ROUND_MINUTES,
  DEFAULT_SCORE_LIMIT,
  type HostForm,
  SPECTATOR_DELAY_CHOICES,
  delayChoiceText,
  hostRequest,
  privateShareText,
  quickPlaySurface,
  roundLimitsText,
  shareLink,
  spectatorDelayText,
} from './host-form';
import { leadersText, leadersTitle } from './leaderboard';
import { formatUrl, parseJoinInput, type Role } from './url';
import { el as h } from './dom';
import { ReplayList } from './replay-list';

const NAME_KEY = 'kappa.name';
const POLL_MS = 2000;
/** After hosting a private match the lobby shows its code this long, then enters it (a match
 * nobody opens a session on within the server's `--unjoined-match-timeout`, 15 s, ends). */
const SHARE_SECONDS = 10;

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
  private readonly share: HTMLElement;
  private timer: number | undefined;
  private shareTimer: number | undefined;
  private readonly replays = new ReplayList();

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
    const priv = h('input', { id: 'host-private', type: 'checkbox' });
    const roundMinutes = h('input', { id: 'host-round-minutes', type: 'number', min: '0', max: '60', value: String(DEFAULT_ROUND_MINUTES) });
    const scoreLimit = h('input', { id: 'host-score-limit', type: 'number', min: '0', step: '500', value: String(DEFAULT_SCORE_LIMIT), class: 'wide' });
    const limits = h('div', { class: 'row', id: 'host-limits' }, 'PvP round ends after ', h('label', {}, roundMinutes, ' min'), ' or at ', h('label', {}, scoreLimit, ' points'), ' (0: no limit)');
    const delay = h('select', { id: 'host-delay', 'aria-label': 'spectator delay' }, ...SPECTATOR_DELAY_CHOICES.map((d) => h('option', { value: String(d) }, delayChoiceText(d))));
    const showLimits = (): void => {
      limits.hidden = !pvp.checked;
    };
    pvp.addEventListener('change', showLimits);
    showLimits();
    const host = h('button', { id: 'host', class: 'primary' }, 'Host a match');
    host.addEventListener('click', () => {
      void this.host({
        surface: surface.value as SurfaceName,
        maxPlayers: Number(maxPlayers.value),
        lives: Number(lives.value),
        pvp: pvp.checked,
        friendlyFire: ff.checked,
        rocks: rocks.checked,
        private: priv.checked,
        roundMinutes: Number(roundMinutes.value),
        scoreLimit: Number(scoreLimit.value),
        spectatorDelaySeconds: Number(delay.value),
      });
    });
    this.share = h('div', { id: 'host-share', class: 'share' });
    this.share.hidden = true;
    const playSurface = h('select', { id: 'play-surface', 'aria-label': 'surface for quick play' }, h('option', { value: '' }, 'any surface'), ...SURFACE_NAMES.map((s) => h('option', { value: s }, s)));
    const playNow = h('button', { id: 'play-now', class: 'primary play-now' }, 'Play now');
    playNow.addEventListener('click', () => {
      void this.playNow(quickPlaySurface(playSurface.value));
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
      h('div', { class: 'row' }, playNow, playSurface, h('span', { class: 'hint' }, 'joins the fullest open match, or starts one')),
      h(
        'fieldset',
        {},
        h('legend', {}, 'Host'),
        h('div', { class: 'row' }, surface),
        h('div', { class: 'row' }, h('label', {}, 'players ', maxPlayers), h('label', {}, 'lives ', lives), h('label', {}, pvp, ' PvP'), h('label', {}, ff, ' friendly fire'), h('label', {}, rocks, ' rocks'), h('label', {}, priv, ' private (unlisted)')),
        limits,
        h('div', { class: 'row' }, delay, h('span', { class: 'hint' }, 'so that spectators cannot help a player')),
        h('div', { class: 'row' }, host),
        this.share,
      ),
      h('fieldset', {}, h('legend', {}, 'Join'), h('div', { class: 'row' }, joinInput, join, watch)),
      h('fieldset', {}, h('legend', {}, 'Live matches'), this.list),
      h('fieldset', { id: 'recent-replays' }, h('legend', {}, 'Recent replays'), this.replays.root),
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
          h('span', {}, `${m.players}/${m.max_players} players · ${m.spectators} watching · ${m.age_seconds}s${m.pvp ? ` · PvP${roundLimitsText(m)}` : ''}${spectatorDelayText(m)}`),
          h('span', { class: 'leaders', title: leadersTitle(m.leaders), 'aria-label': leadersTitle(m.leaders) }, leadersText(m.leaders)),
          join,
          watch,
        );
      }),
    );
  }

  private async playNow(surface: SurfaceName | null): Promise<void> {
    this.say('Finding a match…');
    try {
      const { match, hosted } = await quickPlay(surface);
      this.say(hosted ? `No open match: hosted ${match.code}.` : `Joining ${match.code}.`);
      this.go(formatUrl({ match: match.id, role: 'player', name: this.name() }));
    } catch (e) {
      this.say(`Could not find a match: ${e instanceof Error ? e.message : String(e)}`);
    }
  }

  private async host(form: HostForm): Promise<void> {
    this.say('Hosting…');
    try {
      const created = await hostMatch(hostRequest(form));
      if (created.private === true) {
        this.showShare(created);
        return;
      }
      this.say(`Match ${created.code} hosted.`);
      this.go(formatUrl({ match: created.id, role: 'player', name: this.name() }));
    } catch (e) {
      this.say(`Could not host: ${e instanceof Error ? e.message : String(e)}`);
    }
  }

  /** A private match is not listed: show its code and link, and a button to enter it. */
  private showShare(created: Created): void {
    const link = h('input', { id: 'share-link', readonly: '', value: shareLink(location.origin, created), 'aria-label': 'link to share' });
    link.addEventListener('focus', () => link.select());
    const enter = h('button', { id: 'share-enter', class: 'primary' }, 'Enter the match');
    const countdown = h('span', { class: 'hint', id: 'share-countdown' });
    const go = (): void => {
      window.clearInterval(this.shareTimer);
      this.go(formatUrl({ match: created.id, role: 'player', name: this.name() }));
    };
    enter.addEventListener('click', go);
    this.share.replaceChildren(
      h('p', {}, privateShareText(created)),
      h('div', { class: 'row' }, 'Code ', h('strong', { id: 'share-code', class: 'code' }, created.code), link),
      h('div', { class: 'row' }, enter, countdown),
    );
    this.share.hidden = false;
    this.say(`Private match ${created.code} hosted.`);
    let left = SHARE_SECONDS;
    countdown.textContent = `entering in ${left} s`;
    window.clearInterval(this.shareTimer);
    this.shareTimer = window.setInterval(() => {
      left -= 1;
      countdown.textContent = `entering in ${left} s`;
      if (left <= 0) {
        go();
      }
    }, 1000);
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
    window.clearInterval(this.shareTimer);
    this.replays.dispose();
    this.root.remove();
  }
}
