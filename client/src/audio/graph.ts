/**
 * The synth graph: a sound spec (sounds.ts) → Web Audio nodes on any `BaseAudioContext`, so the
 * live `AudioContext` (engine.ts) and an `OfflineAudioContext` (offline.ts, the browser test)
 * build the very same graph. Per voice: each layer's source (oscillator, or the shared noise
 * buffer) → filter → envelope gain, summed into a voice gain (distance) → stereo panner (bearing)
 * → the master gain → the destination.
 *
 * Buffers are made once per context (`createBank`); a sound allocates only its nodes.
 */

import type { PooledVoice } from './voices';
import type { Filter, Glide, SoundSpec } from './sounds';

/** Seconds of white noise in the shared buffer (looped by the layers that use it). */
const NOISE_SECONDS = 2;
/** The envelope's floor (exponential ramps cannot reach 0). */
const FLOOR = 1e-4;
/** How fast an evicted voice fades, seconds (a click-free stop). */
const FADE = 0.015;

/** What a context's sounds share: made once per context. */
export interface Bank {
  readonly noise: AudioBuffer;
  /** Where the next noise layer starts reading (spread so that voices do not phase). */
  nextOffset: number;
}

/** White noise from a fixed seed (the same buffer every run: renders are reproducible). */
export function createBank(ctx: BaseAudioContext): Bank {
  const length = Math.floor(ctx.sampleRate * NOISE_SECONDS);
  const noise = ctx.createBuffer(1, length, ctx.sampleRate);
  const data = noise.getChannelData(0);
  let s = 0x2545f491;
  for (let i = 0; i < length; i++) {
    // xorshift32
    s ^= s << 13;
    s ^= s >>> 17;
    s ^= s << 5;
    data[i] = (s >>> 0) / 0x80000000 - 1;
  }
  return { noise, nextOffset: 0 };
}

/** The master gain, connected to the destination. */
export function createMaster(ctx: BaseAudioContext, gain: number): GainNode {
  const master = ctx.createGain();
  master.gain.value = gain;
  master.connect(ctx.destination);
  return master;
}

/** A sounding voice. */
export interface Voice extends PooledVoice {
  /** When it ends (one-shots: known at start; loops: +∞ until released). */
  end: number;
  /** Silence it now (a short fade). */
  stop(): void;
  /** A loop: fall away over its decay from `when` (default now). One-shots end by themselves. */
  release(when?: number): void;
}

/** Drop a param's automation after `t`, holding the value it has then (where the browser can). */
function holdAt(param: AudioParam, t: number): void {
  if (typeof param.cancelAndHoldAtTime === 'function') {
    param.cancelAndHoldAtTime(t);
  } else {
    param.cancelScheduledValues(t);
  }
}

function glide(param: AudioParam, g: Glide, t0: number, t1: number, loop: boolean): void {
  param.setValueAtTime(g[0], t0);
  if (!loop && g[1] !== g[0]) {
    param.exponentialRampToValueAtTime(g[1], t1);
  }
}

function makeFilter(ctx: BaseAudioContext, f: Filter, t0: number, t1: number, loop: boolean): BiquadFilterNode {
  const node = ctx.createBiquadFilter();
  node.type = f.type;
  node.Q.value = f.q;
  glide(node.frequency, f.cutoff, t0, t1, loop);
  return node;
}

/**
 * Start `spec` at `when` (context seconds) panned by `pan` (−1 … 1) at `gain` (0 … 1) into `out`.
 * Returns its voice; the nodes disconnect themselves when the last source ends.
 */
export function startSound(ctx: BaseAudioContext, bank: Bank, out: AudioNode, spec: SoundSpec, when: number, pan: number, gain: number): Voice {
  const voiceGain = ctx.createGain();
  voiceGain.gain.value = gain;
  const panner = ctx.createStereoPanner();
  panner.pan.value = pan;
  voiceGain.connect(panner);
  panner.connect(out);
  const sources: AudioScheduledSourceNode[] = [];
  const envelopes: { gain: GainNode; decay: number }[] = [];
  let end = when;
  for (const layer of spec.layers) {
    const t0 = when + layer.at;
    const t1 = t0 + layer.attack + layer.decay;
    end = Math.max(end, t1);
    let src: AudioScheduledSourceNode;
    if (layer.source === 'noise') {
      const n = ctx.createBufferSource();
      n.buffer = bank.noise;
      n.loop = true;
      n.loopStart = 0;
      n.loopEnd = bank.noise.duration;
      const offset = bank.nextOffset;
      bank.nextOffset = (bank.nextOffset + 0.37) % bank.noise.duration;
      n.start(t0, offset);
      src = n;
    } else {
      const o = ctx.createOscillator();
      o.type = layer.source;
      glide(o.frequency, layer.pitch, t0, t1, spec.loop);
      o.start(t0);
      src = o;
    }
    const env = ctx.createGain();
    env.gain.setValueAtTime(0, t0);
    env.gain.linearRampToValueAtTime(layer.peak, t0 + layer.attack);
    if (!spec.loop) {
      env.gain.exponentialRampToValueAtTime(FLOOR, t1);
      env.gain.setValueAtTime(0, t1);
      src.stop(t1 + 0.01);
    }
    const filter = layer.filter === null ? null : makeFilter(ctx, layer.filter, t0, t1, spec.loop);
    if (filter === null) {
      src.connect(env);
    } else {
      src.connect(filter);
      filter.connect(env);
    }
    env.connect(voiceGain);
    sources.push(src);
    envelopes.push({ gain: env, decay: layer.decay });
  }
  let running = sources.length;
  const done = (): void => {
    running -= 1;
    if (running === 0) {
      panner.disconnect();
    }
  };
  for (const s of sources) {
    s.addEventListener('ended', done, { once: true });
  }
  const voice: Voice = {
    end: spec.loop ? Infinity : end,
    stop: () => {
      const now = ctx.currentTime;
      voiceGain.gain.cancelScheduledValues(now);
      voiceGain.gain.setValueAtTime(voiceGain.gain.value, now);
      voiceGain.gain.linearRampToValueAtTime(0, now + FADE);
      for (const s of sources) {
        s.stop(now + FADE + 0.005);
      }
      voice.end = Math.min(voice.end, now + FADE);
    },
    release: (at?: number) => {
      const t = Math.max(at ?? ctx.currentTime, ctx.currentTime);
      let last = t;
      for (const e of envelopes) {
        holdAt(e.gain.gain, t);
        // from wherever the envelope is (a release inside the attack does not jump to the peak)
        e.gain.gain.setTargetAtTime(0, t, e.decay / 5);
        last = Math.max(last, t + e.decay);
      }
      for (const s of sources) {
        s.stop(last + 0.01);
      }
      voice.end = Math.min(voice.end, last);
    },
  };
  return voice;
}
