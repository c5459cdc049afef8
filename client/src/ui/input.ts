/**
 * Input → the protocol's button bits (1 left, 2 right, 4 thrust, 8 fire): keyboard (remappable
 * key bindings, by default arrows / WASD + space), the Gamepad API (stick or d-pad, A / right
 * trigger), on-screen touch buttons. Also the keys the app keeps for itself (help, Esc, Tab),
 * which no binding may take, the watch key, and readable key names.
 */

export const LEFT = 1;
export const RIGHT = 2;
export const THRUST = 4;
export const FIRE = 8;

/** What a key can be bound to. */
export type Action = 'left' | 'right' | 'thrust' | 'fire';
export const ACTIONS: readonly Action[] = ['left', 'right', 'thrust', 'fire'];
export const ACTION_BITS: { readonly [A in Action]: number } = { left: LEFT, right: RIGHT, thrust: THRUST, fire: FIRE };

/** Each action's keys (`KeyboardEvent.code`s). */
export type Bindings = { readonly [A in Action]: readonly string[] };

/** The bindings of a first visit (and of "reset keys"). */
export const DEFAULT_BINDINGS: Bindings = {
  left: ['ArrowLeft', 'KeyA'],
  right: ['ArrowRight', 'KeyD'],
  thrust: ['ArrowUp', 'KeyW'],
  fire: ['Space'],
};

/** Keys bound to an action, at most (a key-remap row shows this many slots). */
export const MAX_KEYS_PER_ACTION = 3;

/** Keys the app itself uses: help (`?` is Shift+Slash, `H`), closing dialogs, moving focus. */
export const RESERVED_CODES: ReadonlySet<string> = new Set(['KeyH', 'Slash', 'Escape', 'Tab']);

/**
 * The watch key: a viewer without a ship (out of lives, respawning, spectating) follows the next
 * flying ship. Not reserved: it acts only while the viewer has no ship, when bindings do nothing.
 */
export const WATCH_KEY = 'KeyC';

/** The key → button map of a set of bindings. */
export function keyMap(bindings: Bindings): ReadonlyMap<string, number> {
  const m = new Map<string, number>();
  for (const a of ACTIONS) {
    for (const code of bindings[a]) {
      m.set(code, (m.get(code) ?? 0) | ACTION_BITS[a]);
    }
  }
  return m;
}

const DEFAULT_KEY_MAP = keyMap(DEFAULT_BINDINGS);

/** The buttons from a set of held key codes. */
export function buttonsFromKeys(held: ReadonlySet<string>, keys: ReadonlyMap<string, number> = DEFAULT_KEY_MAP): number {
  let b = 0;
  for (const k of held) {
    b |= keys.get(k) ?? 0;
  }
  return b;
}

/** A key code as a person reads it: `KeyA` → `A`, `ArrowLeft` → `←`, `Digit1` → `1`. */
export function keyLabel(code: string): string {
  const arrows: Readonly<Record<string, string>> = { ArrowLeft: '←', ArrowRight: '→', ArrowUp: '↑', ArrowDown: '↓' };
  const arrow = arrows[code];
  if (arrow !== undefined) {
    return arrow;
  }
  const m = /^(?:Key|Digit)(.)$/.exec(code);
  if (m !== null && m[1] !== undefined) {
    return m[1];
  }
  const numpad = /^Numpad(.+)$/.exec(code);
  if (numpad !== null && numpad[1] !== undefined) {
    return `Num ${numpad[1]}`;
  }
  const sided = /^(Shift|Control|Alt|Meta)(Left|Right)$/.exec(code);
  if (sided !== null && sided[1] !== undefined && sided[2] !== undefined) {
    return `${sided[2]} ${sided[1] === 'Control' ? 'Ctrl' : sided[1]}`;
  }
  return code;
}

/** The buttons of a gamepad's state. */
export function buttonsFromGamepad(axes: readonly number[], pressed: readonly boolean[]): number {
  let b = 0;
  const x = axes[0] ?? 0;
  if (x < -0.4 || pressed[14] === true) {
    b |= LEFT;
  }
  if (x > 0.4 || pressed[15] === true) {
    b |= RIGHT;
  }
  if ((axes[1] ?? 0) < -0.5 || pressed[12] === true || pressed[7] === true) {
    b |= THRUST;
  }
  if (pressed[0] === true || pressed[5] === true) {
    b |= FIRE;
  }
  return b;
}

/** Keyboard, gamepad and touch, merged. */
export class InputState {
  private readonly held = new Set<string>();
  private touch = 0;
  private readonly disposers: (() => void)[] = [];
  private keys: ReadonlyMap<string, number>;
  private enabled = true;

  constructor(target: Window, bindings: Bindings = DEFAULT_BINDINGS) {
    this.keys = keyMap(bindings);
    const down = (e: KeyboardEvent): void => {
      if (!this.enabled || e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) {
        return;
      }
      if (this.keys.has(e.code)) {
        this.held.add(e.code);
        e.preventDefault();
      }
    };
    const up = (e: KeyboardEvent): void => {
      this.held.delete(e.code);
    };
    const blur = (): void => this.held.clear();
    target.addEventListener('keydown', down);
    target.addEventListener('keyup', up);
    target.addEventListener('blur', blur);
    this.disposers.push(() => {
      target.removeEventListener('keydown', down);
      target.removeEventListener('keyup', up);
      target.removeEventListener('blur', blur);
    });
  }

  /** Use new key bindings (keys held now are released). */
  setBindings(bindings: Bindings): void {
    this.keys = keyMap(bindings);
    this.held.clear();
  }

  /** Off: no buttons and no keys taken (while a dialog is open); held keys are released. */
  setEnabled(on: boolean): void {
    this.enabled = on;
    if (!on) {
      this.held.clear();
      this.touch = 0;
    }
  }

  /** On-screen buttons: each element holds its bit while pressed. */
  bindTouch(el: HTMLElement, bit: number): void {
    const on = (e: Event): void => {
      e.preventDefault();
      this.touch |= bit;
      el.classList.add('held');
    };
    const off = (e: Event): void => {
      e.preventDefault();
      this.touch &= ~bit;
      el.classList.remove('held');
    };
    el.addEventListener('pointerdown', on);
    el.addEventListener('pointerup', off);
    el.addEventListener('pointercancel', off);
    el.addEventListener('pointerleave', off);
  }

  /** The buttons held now. */
  buttons(): number {
    if (!this.enabled) {
      return 0;
    }
    let b = buttonsFromKeys(this.held, this.keys) | this.touch;
    const pads = typeof navigator.getGamepads === 'function' ? navigator.getGamepads() : [];
    for (const p of pads) {
      if (p !== null) {
        b |= buttonsFromGamepad(
          p.axes,
          p.buttons.map((x) => x.pressed),
        );
      }
    }
    return b;
  }

  dispose(): void {
    for (const d of this.disposers) {
      d();
    }
  }
}
