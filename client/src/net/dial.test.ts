// The transport choice alone (fake transports, a hand-driven timer): WebTransport kept when it
// opens in time, the WebSocket dialled when it fails or is late, and reconnects that stay there.

import { describe, expect, it } from 'vitest';
import { fallbackDialer, transportChoice } from './dial';
import type { After, KindedTransport } from './dial';
import type { TransportSink } from './transport';

/** A transport the test opens or fails by hand. */
class Fake implements KindedTransport {
  closed = false;
  sent: Uint8Array[] = [];
  constructor(
    readonly kind: string,
    readonly sink: TransportSink,
    readonly ackIntervalSnapshots?: number,
  ) {}
  send(b: Uint8Array): void {
    this.sent.push(b);
  }
  close(): void {
    this.closed = true;
  }
}

function harness() {
  const made: Fake[] = [];
  const timers: { ms: number; f: () => void; live: boolean }[] = [];
  const after: After = (ms, f) => {
    const t = { ms, f, live: true };
    timers.push(t);
    return () => {
      t.live = false;
    };
  };
  const fire = (): void => {
    for (const t of timers.splice(0)) if (t.live) t.f();
  };
  const log: string[] = [];
  const sink: TransportSink = {
    opened: () => log.push('opened'),
    received: (b) => log.push(`got ${b.length}`),
    closed: (r) => log.push(`closed ${r}`),
  };
  const dial = fallbackDialer(
    (s) => {
      const f = new Fake('wt', s, 1);
      made.push(f);
      return f;
    },
    (s) => {
      const f = new Fake('ws', s);
      made.push(f);
      return f;
    },
    after,
  );
  return { made, fire, log, sink, dial };
}

describe('the transport choice', () => {
  it('reads ?transport=ws|wt and defaults to auto', () => {
    expect(transportChoice('?match=a&transport=ws')).toBe('ws');
    expect(transportChoice('?transport=wt')).toBe('wt');
    expect(transportChoice('?transport=udp')).toBe('auto');
    expect(transportChoice('')).toBe('auto');
  });
});

describe('WebTransport first, WebSocket as the fallback', () => {
  it('keeps WebTransport when it opens in time', () => {
    const h = harness();
    const t = h.dial(h.sink);
    h.made[0]?.sink.opened();
    h.fire();
    expect(h.made.map((m) => m.kind)).toEqual(['wt']);
    expect(t.kind).toBe('wt');
    expect(t.ackIntervalSnapshots).toBe(1);
    h.made[0]?.sink.received(new Uint8Array(3));
    h.made[0]?.sink.closed('bye');
    expect(h.log).toEqual(['opened', 'got 3', 'closed bye']);
    expect(h.dial.failedOver()).toBe(false);
  });

  it('falls back when WebTransport fails before opening, and stays on the WebSocket', () => {
    const h = harness();
    const t = h.dial(h.sink);
    h.made[0]?.sink.closed('UDP blocked');
    expect(h.made.map((m) => m.kind)).toEqual(['wt', 'ws']);
    expect(h.made[0]?.closed).toBe(true);
    expect(h.log).toEqual([]);
    h.made[1]?.sink.opened();
    t.send(new Uint8Array([1]));
    expect(h.made[1]?.sent.length).toBe(1);
    expect(t.kind).toBe('ws');
    expect(t.ackIntervalSnapshots).toBeUndefined();
    expect(h.log).toEqual(['opened']);
    // A reconnect goes straight to the WebSocket.
    h.dial(h.sink);
    expect(h.made.map((m) => m.kind)).toEqual(['wt', 'ws', 'ws']);
  });

  it('falls back when WebTransport does not open within the timeout', () => {
    const h = harness();
    h.dial(h.sink);
    h.fire();
    expect(h.made.map((m) => m.kind)).toEqual(['wt', 'ws']);
    // The late WebTransport is ignored.
    h.made[0]?.sink.opened();
    expect(h.log).toEqual([]);
  });
});
