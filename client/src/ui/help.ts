/**
 * The help overlay: a modal dialog opened with `?` or `H` (and by itself on the first visit),
 * closed with Esc, the same key or its button. It shows the controls for keyboard (the current
 * bindings, each a button: click it, press a key to rebind), gamepad and touch, the sound
 * controls (volume, mute) and one line on the surface being played. Focus stays inside while it
 * is open and returns where it was on close. Every change goes through the settings store.
 */

import type { SurfaceName } from '../geom/surface';
import { ACTIONS, type Action, DEFAULT_BINDINGS, MAX_KEYS_PER_ACTION, keyLabel } from './input';
import { type SettingsStore, rebind } from './settings';
import { el } from './dom';

/** One line per surface: what is glued and what that does to a ship. */
export const SURFACE_HELP: { readonly [S in SurfaceName]: string } = {
  torus: 'Flat torus (κ = 0): opposite edges of the square are glued — fly out of one side and you come back in on the other.',
  elliptic: 'RP² (κ = +1): antipodal rim points are glued — what crosses the rim comes back from the opposite side, mirrored.',
  genus2: 'Genus-2 surface (κ = −1): a regular octagon with angles π/4, opposite edges glued — hyperbolic: room opens out faster than on a plane.',
};

export const ACTION_LABELS: { readonly [A in Action]: string } = {
  left: 'Turn left',
  right: 'Turn right',
  thrust: 'Thrust',
  fire: 'Fire',
};

const GAMEPAD_LINES = [
  'Left stick or d-pad: turn',
  'Stick up, d-pad up or right trigger (RT): thrust',
  'A or right bumper (RB): fire (held: repeats)',
];
const TOUCH_LINES = ['◀ ▶ (bottom right): turn', '▲: thrust', '●: fire (hold to repeat)'];

/** Whether a key event is typing into a text field (the help keys must not fire there). */
export function typing(target: EventTarget | null): boolean {
  if (target instanceof HTMLInputElement) {
    return !['range', 'checkbox', 'radio', 'button'].includes(target.type);
  }
  return target instanceof HTMLTextAreaElement || target instanceof HTMLSelectElement || (target instanceof HTMLElement && target.isContentEditable);
}


export class HelpOverlay {
  readonly root: HTMLElement;
  private readonly dialog: HTMLElement;
  private readonly surfaceLine: HTMLElement;
  private readonly keys: HTMLElement;
  private readonly remapStatus: HTMLElement;
  private readonly volume: HTMLInputElement;
  private readonly volumeValue: HTMLOutputElement;
  private readonly mute: HTMLButtonElement;
  private readonly closeButton: HTMLButtonElement;
  /** The binding slot waiting for a key, or null. */
  private capturing: { action: Action; index: number } | null = null;
  private returnFocus: HTMLElement | null = null;

  constructor(
    parent: HTMLElement,
    private readonly store: SettingsStore,
    /** The surface being played (null: the lobby, all three are explained). */
    private readonly surface: () => SurfaceName | null,
    /** Told when the dialog opens (true) and closes (false). */
    private readonly onToggle: (open: boolean) => void,
  ) {
    this.closeButton = el('button', { id: 'help-close', class: 'help-close', type: 'button' }, 'Close');
    this.closeButton.addEventListener('click', () => this.close());
    this.surfaceLine = el('div', { id: 'help-surface', class: 'help-surface' });
    this.keys = el('table', { id: 'help-keys', class: 'help-keys' });
    this.remapStatus = el('div', { id: 'help-remap-status', class: 'help-remap-status', role: 'status', 'aria-live': 'polite' });
    const reset = el('button', { id: 'help-reset-keys', type: 'button' }, 'Reset keys');
    reset.addEventListener('click', () => {
      this.capturing = null;
      this.store.update({ bindings: DEFAULT_BINDINGS });
      this.remapStatus.textContent = 'Keys reset to the defaults.';
    });
    this.volume = el('input', { id: 'help-volume', type: 'range', min: '0', max: '100', step: '1' });
    this.volumeValue = el('output', { id: 'help-volume-value', for: 'help-volume' });
    this.volume.addEventListener('input', () => this.store.update({ volume: Number(this.volume.value) / 100 }));
    this.mute = el('button', { id: 'help-mute', type: 'button', class: 'toggle' });
    this.mute.addEventListener('click', () => this.store.update({ muted: !this.store.value.muted }));
    const list = (lines: readonly string[]): HTMLElement => el('ul', {}, ...lines.map((l) => el('li', {}, l)));
    this.dialog = el(
      'div',
      { class: 'help', role: 'dialog', 'aria-modal': 'true', 'aria-labelledby': 'help-title', 'aria-describedby': 'help-surface' },
      el('div', { class: 'help-head' }, el('h2', { id: 'help-title' }, 'How to play'), this.closeButton),
      this.surfaceLine,
      el('h3', {}, 'Keyboard'),
      el('p', { class: 'help-note' }, 'Click a key to change it, then press the new key (Esc cancels).'),
      this.keys,
      el('div', { class: 'help-row' }, reset, this.remapStatus),
      el('p', { class: 'help-note' }, '? or H: this help · Esc: close it · C: watch the next ship (when out of lives or spectating, follow camera)'),
      el('h3', {}, 'Gamepad'),
      list(GAMEPAD_LINES),
      el('h3', {}, 'Touch'),
      list(TOUCH_LINES),
      el('h3', {}, 'Sound'),
      el('div', { class: 'help-row' }, el('label', { for: 'help-volume' }, 'Volume'), this.volume, this.volumeValue, this.mute),
    );
    this.root = el('div', { id: 'help', class: 'help-backdrop hidden' }, this.dialog);
    // a click on the backdrop (outside the dialog) closes it
    this.root.addEventListener('pointerdown', (e) => {
      if (e.target === this.root) {
        this.close();
      }
    });
    parent.append(this.root);
    window.addEventListener('keydown', (e) => this.onKey(e), { capture: true });
    document.addEventListener('focusin', (e) => {
      if (this.isOpen && e.target instanceof Node && !this.dialog.contains(e.target)) {
        this.closeButton.focus();
      }
    });
    store.subscribe(() => this.sync());
    this.sync();
  }

  get isOpen(): boolean {
    return !this.root.classList.contains('hidden');
  }

  open(): void {
    if (this.isOpen) {
      return;
    }
    this.returnFocus = document.activeElement instanceof HTMLElement ? document.activeElement : null;
    this.capturing = null;
    this.remapStatus.textContent = '';
    this.sync();
    this.root.classList.remove('hidden');
    this.closeButton.focus();
    this.onToggle(true);
  }

  close(): void {
    if (!this.isOpen) {
      return;
    }
    this.capturing = null;
    this.root.classList.add('hidden');
    if (!this.store.value.helpSeen) {
      this.store.update({ helpSeen: true });
    }
    this.returnFocus?.focus();
    this.returnFocus = null;
    this.onToggle(false);
  }

  toggle(): void {
    if (this.isOpen) {
      this.close();
    } else {
      this.open();
    }
  }

  private onKey(e: KeyboardEvent): void {
    if (this.capturing !== null) {
      e.preventDefault();
      e.stopImmediatePropagation();
      this.takeKey(e.code);
      return;
    }
    const helpKey = (e.key === '?' || e.code === 'KeyH') && !e.ctrlKey && !e.metaKey && !e.altKey;
    if (!this.isOpen) {
      if (helpKey && !typing(e.target)) {
        e.preventDefault();
        this.open();
      }
      return;
    }
    if (e.code === 'Escape' || helpKey) {
      e.preventDefault();
      e.stopImmediatePropagation();
      this.close();
    } else if (e.code === 'Tab') {
      this.trapTab(e);
    }
  }

  /** Tab and Shift+Tab cycle through the dialog's controls. */
  private trapTab(e: KeyboardEvent): void {
    const items = [...this.dialog.querySelectorAll<HTMLElement>('button, input, [tabindex="0"]')].filter((x) => !x.hasAttribute('disabled'));
    const first = items[0];
    const last = items[items.length - 1];
    if (first === undefined || last === undefined) {
      return;
    }
    const at = document.activeElement;
    if (e.shiftKey && (at === first || !this.dialog.contains(at))) {
      e.preventDefault();
      last.focus();
    } else if (!e.shiftKey && (at === last || !this.dialog.contains(at))) {
      e.preventDefault();
      first.focus();
    }
  }

  private takeKey(code: string): void {
    const slot = this.capturing;
    if (slot === null) {
      return;
    }
    if (code === 'Escape') {
      this.capturing = null;
      this.remapStatus.textContent = 'Unchanged.';
      this.sync();
      return;
    }
    const next = rebind(this.store.value.bindings, slot.action, slot.index, code);
    if (next === null) {
      this.remapStatus.textContent = `${keyLabel(code)} is kept for the help and for moving focus: pick another key.`;
      return;
    }
    this.capturing = null;
    this.store.update({ bindings: next });
    this.remapStatus.textContent = `${ACTION_LABELS[slot.action]}: ${keyLabel(code)}.`;
    this.keys.querySelector<HTMLElement>(`button[data-action="${slot.action}"][data-index="${slot.index}"]`)?.focus();
  }

  private startCapture(action: Action, index: number): void {
    this.capturing = { action, index };
    this.remapStatus.textContent = `Press a key for ${ACTION_LABELS[action]} (Esc cancels)…`;
    this.sync();
    this.keys.querySelector<HTMLElement>(`button[data-action="${action}"][data-index="${index}"]`)?.focus();
  }

  /** Show the current settings and surface (the app calls it when the match shown changes). */
  sync(): void {
    const s = this.store.value;
    const sim = this.surface();
    this.surfaceLine.replaceChildren(
      ...(sim !== null ? [SURFACE_HELP[sim]] : Object.values(SURFACE_HELP)).map((line) => el('p', {}, line)),
    );
    this.surfaceLine.dataset['surface'] = sim ?? 'all';
    const rows = ACTIONS.map((a) => {
      const keys = s.bindings[a];
      const cells: HTMLElement[] = keys.map((code, i) => {
        const waiting = this.capturing?.action === a && this.capturing.index === i;
        const b = el(
          'button',
          { type: 'button', class: `binding${waiting ? ' waiting' : ''}`, 'data-action': a, 'data-index': String(i), 'data-code': code, 'aria-label': `${ACTION_LABELS[a]}: ${keyLabel(code)}. Press to change.` },
          waiting ? 'press a key…' : keyLabel(code),
        );
        b.addEventListener('click', () => this.startCapture(a, i));
        return b;
      });
      if (keys.length < MAX_KEYS_PER_ACTION) {
        const i = keys.length;
        const waiting = this.capturing?.action === a && this.capturing.index === i;
        const add = el(
          'button',
          { type: 'button', class: `binding add${waiting ? ' waiting' : ''}`, 'data-action': a, 'data-index': String(i), 'aria-label': `Add a key for ${ACTION_LABELS[a]}` },
          waiting ? 'press a key…' : '+',
        );
        add.addEventListener('click', () => this.startCapture(a, i));
        cells.push(add);
      }
      return el('tr', { 'data-action': a }, el('th', { scope: 'row' }, ACTION_LABELS[a]), el('td', {}, ...cells));
    });
    const focused = document.activeElement;
    const refocus = focused instanceof HTMLElement && this.keys.contains(focused) ? { a: focused.dataset['action'], i: focused.dataset['index'] } : null;
    this.keys.replaceChildren(el('tbody', {}, ...rows));
    if (refocus !== null) {
      this.keys.querySelector<HTMLElement>(`button[data-action="${refocus.a ?? ''}"][data-index="${refocus.i ?? ''}"]`)?.focus();
    }
    const pct = Math.round(s.volume * 100);
    if (this.volume.value !== String(pct)) {
      this.volume.value = String(pct);
    }
    this.volumeValue.textContent = `${pct} %`;
    this.mute.textContent = s.muted ? 'Sound: off' : 'Sound: on';
    this.mute.setAttribute('aria-pressed', String(s.muted));
    this.mute.setAttribute('aria-label', 'Mute');
  }
}
