/**
 * The sound-parameter table: every sound the game makes, as data. A sound is a few layers, each
 * an oscillator (with a pitch glide) or the shared white noise through a filter (with a cutoff
 * glide), shaped by an envelope: a linear rise to `peak` over `attack`, then an exponential fall
 * over `decay`. A looping sound (thrust) holds its peak until it is stopped and then falls over
 * `decay`. graph.ts turns a spec into Web Audio nodes; nothing here touches the audio API.
 */

export type Wave = 'sine' | 'square' | 'sawtooth' | 'triangle';
export type FilterKind = 'lowpass' | 'bandpass' | 'highpass';

/** A frequency glide, Hz: from the layer's start to the end of its envelope. */
export type Glide = readonly [from: number, to: number];

export interface Filter {
  readonly type: FilterKind;
  readonly cutoff: Glide;
  readonly q: number;
}

interface Envelope {
  /** Start, seconds after the sound's start. */
  readonly at: number;
  readonly attack: number;
  readonly decay: number;
  /** Peak gain of the layer (0 … 1]. */
  readonly peak: number;
}

export interface ToneLayer extends Envelope {
  readonly source: Wave;
  readonly pitch: Glide;
  readonly filter: Filter | null;
}

export interface NoiseLayer extends Envelope {
  readonly source: 'noise';
  readonly filter: Filter;
}

export type Layer = ToneLayer | NoiseLayer;

export interface SoundSpec {
  readonly layers: readonly Layer[];
  /** Holds until stopped (thrust); otherwise a one-shot. */
  readonly loop: boolean;
}

export type SoundName = 'thrust' | 'fire' | 'rockSmall' | 'rockMedium' | 'rockLarge' | 'shipExplosion' | 'waveStarted' | 'roundOver';

const lp = (from: number, to: number, q = 0.7): Filter => ({ type: 'lowpass', cutoff: [from, to], q });

/** A note of a jingle: a triangle or square tone at `at`. */
function note(source: Wave, hz: number, at: number, decay: number, peak: number): ToneLayer {
  return { source, pitch: [hz, hz], at, attack: 0.01, decay, peak, filter: lp(2400, 1800) };
}

export const SOUNDS: { readonly [N in SoundName]: SoundSpec } = {
  thrust: {
    loop: true,
    layers: [
      { source: 'noise', at: 0, attack: 0.06, decay: 0.15, peak: 0.3, filter: lp(520, 520, 0.9) },
      { source: 'sawtooth', pitch: [58, 58], at: 0, attack: 0.08, decay: 0.15, peak: 0.08, filter: lp(240, 240) },
    ],
  },
  fire: {
    loop: false,
    layers: [
      { source: 'square', pitch: [1500, 260], at: 0, attack: 0.002, decay: 0.13, peak: 0.3, filter: lp(5000, 1200) },
      { source: 'noise', at: 0, attack: 0.001, decay: 0.03, peak: 0.2, filter: { type: 'highpass', cutoff: [3000, 3000], q: 0.7 } },
    ],
  },
  rockSmall: {
    loop: false,
    layers: [
      { source: 'noise', at: 0, attack: 0.003, decay: 0.25, peak: 0.55, filter: { type: 'bandpass', cutoff: [2600, 900], q: 1.2 } },
      { source: 'triangle', pitch: [520, 200], at: 0, attack: 0.003, decay: 0.12, peak: 0.25, filter: null },
    ],
  },
  rockMedium: {
    loop: false,
    layers: [
      { source: 'noise', at: 0, attack: 0.004, decay: 0.45, peak: 0.7, filter: lp(1700, 380) },
      { source: 'triangle', pitch: [260, 90], at: 0, attack: 0.004, decay: 0.25, peak: 0.3, filter: null },
    ],
  },
  rockLarge: {
    loop: false,
    layers: [
      { source: 'noise', at: 0, attack: 0.005, decay: 0.8, peak: 0.85, filter: lp(950, 140) },
      { source: 'sine', pitch: [120, 38], at: 0, attack: 0.005, decay: 0.6, peak: 0.45, filter: null },
    ],
  },
  shipExplosion: {
    loop: false,
    layers: [
      { source: 'noise', at: 0, attack: 0.004, decay: 1.4, peak: 0.9, filter: lp(2200, 90) },
      { source: 'sawtooth', pitch: [190, 32], at: 0, attack: 0.004, decay: 0.9, peak: 0.3, filter: lp(900, 120) },
      { source: 'noise', at: 0.12, attack: 0.02, decay: 0.7, peak: 0.4, filter: { type: 'bandpass', cutoff: [700, 200], q: 0.9 } },
    ],
  },
  waveStarted: {
    loop: false,
    layers: [note('triangle', 392, 0, 0.28, 0.35), note('triangle', 523.25, 0.12, 0.28, 0.35), note('triangle', 659.25, 0.24, 0.45, 0.4)],
  },
  roundOver: {
    loop: false,
    layers: [
      note('square', 523.25, 0, 0.35, 0.18),
      note('square', 440, 0.2, 0.35, 0.18),
      note('square', 349.23, 0.4, 0.35, 0.18),
      note('square', 261.63, 0.6, 0.8, 0.22),
    ],
  },
};

export const SOUND_NAMES = Object.keys(SOUNDS) as readonly SoundName[];

/** The sound of a destroyed rock by its size (0 small, 1 medium, 2 large; the view's `size`). */
export function rockSound(size: number): SoundName {
  return size <= 0 ? 'rockSmall' : size === 1 ? 'rockMedium' : 'rockLarge';
}

/** When the last layer of a one-shot has died away, seconds after its start (a loop: its release). */
export function soundDuration(spec: SoundSpec): number {
  let end = 0;
  for (const l of spec.layers) {
    end = Math.max(end, spec.loop ? l.decay : l.at + l.attack + l.decay);
  }
  return end;
}
