/**
 * Input → the protocol's button bits (1 left, 2 right, 4 thrust, 8 fire): keyboard (arrows /
 * WASD + space), the Gamepad API (stick or d-pad, A / right trigger), on-screen touch buttons.
 */

export const LEFT = 1;
export const RIGHT = 2;
export const THRUST = 4;
export const FIRE = 8;

const KEYS: Readonly<Record<string, number>> = {
  ArrowLeft: LEFT,
  KeyA: LEFT,
  ArrowRight: RIGHT,
  KeyD: RIGHT,
  ArrowUp: THRUST,
  KeyW: THRUST,
  Space: FIRE,
};

/** The buttons from a set of held key codes. */
export function buttonsFromKeys(held: ReadonlySet<string>): number {
  let b = 0;
  for (const k of held) {
    b |= KEYS[k] ?? 0;
  }
  return b;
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

  constructor(target: Window) {
    const down = (e: KeyboardEvent): void => {
      if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) {
        return;
      }
      if (KEYS[e.code] !== undefined) {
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
    let b = buttonsFromKeys(this.held) | this.touch;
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
