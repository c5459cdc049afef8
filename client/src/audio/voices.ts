/**
 * A bounded set of sounding voices: at most `max` at once, the oldest dropped (and stopped)
 * when a new one would go over, finished ones forgotten. Pure bookkeeping on end times, so the
 * policy is tested without an audio context; the engine stores its Web Audio voices here.
 */

/** What the pool needs of a voice. */
export interface PooledVoice {
  /** When the voice has finished sounding (the audio clock, seconds). */
  readonly end: number;
  /** Silence it now (an evicted voice). */
  stop(): void;
}

export class VoicePool<V extends PooledVoice> {
  private readonly voices: V[] = [];

  constructor(readonly max: number) {
    if (!Number.isInteger(max) || max < 1) {
      throw new RangeError(`a voice pool holds at least one voice (got ${max})`);
    }
  }

  /** Voices still sounding (after the last `prune`/`admit`). */
  get size(): number {
    return this.voices.length;
  }

  /** Forget voices that ended at or before `now`. */
  prune(now: number): void {
    let w = 0;
    for (const v of this.voices) {
      if (v.end > now) {
        this.voices[w++] = v;
      }
    }
    this.voices.length = w;
  }

  /**
   * Make room for one more voice at `now` (finished voices forgotten, then the oldest stopped
   * while the pool is full) and return how many were stopped. Call before building the voice.
   */
  makeRoom(now: number): number {
    this.prune(now);
    let dropped = 0;
    while (this.voices.length >= this.max) {
      const oldest = this.voices.shift();
      oldest?.stop();
      dropped += 1;
    }
    return dropped;
  }

  /** Add a voice (after `makeRoom`). Returns how many older ones were stopped to fit it. */
  admit(voice: V, now: number): number {
    const dropped = this.makeRoom(now);
    this.voices.push(voice);
    return dropped;
  }

  /** Stop and forget every voice. */
  clear(): void {
    for (const v of this.voices) {
      v.stop();
    }
    this.voices.length = 0;
  }
}
