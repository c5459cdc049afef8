/**
 * Test support: drives a fake server and client sessions on one fake clock in 1 ms steps,
 * with a frame callback at a fixed frame rate (the renderer's loop).
 */

import type { Session } from '../session';
import { FakeClock, FakeServer } from './fake-server';
import type { FakeServerOptions } from './fake-server';

export class Sim {
  readonly clock: FakeClock;
  readonly server: FakeServer;
  readonly sessions: Session[] = [];
  frameMs = 1000 / 60;
  onFrame: ((nowMs: number) => void) | null = null;
  private nextFrame = 0;

  constructor(options: Omit<FakeServerOptions, 'clock'>, clock = new FakeClock()) {
    this.clock = clock;
    this.server = new FakeServer({ ...options, clock });
  }

  add(s: Session): Session {
    this.sessions.push(s);
    s.start();
    return s;
  }

  /** Run for `ms` of fake time. */
  advance(ms: number): void {
    const end = this.clock.now + ms;
    while (this.clock.now < end) {
      this.clock.now += 1;
      this.server.pump();
      for (const s of this.sessions) s.update();
      if (this.onFrame !== null && this.clock.now >= this.nextFrame) {
        this.nextFrame += this.frameMs;
        if (this.nextFrame < this.clock.now) this.nextFrame = this.clock.now + this.frameMs;
        this.onFrame(this.clock.now);
      }
    }
  }

  /** Run until `cond` holds (at most `maxMs`); returns whether it did. */
  until(cond: () => boolean, maxMs = 10_000): boolean {
    const end = this.clock.now + maxMs;
    while (this.clock.now < end) {
      if (cond()) return true;
      this.advance(1);
    }
    return cond();
  }
}
