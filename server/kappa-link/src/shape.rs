//! What one direction of the link does to a packet: [`Shape`] (the settings) and [`DelayLine`]
//! (the decision per packet, a pure function of the arrival time, the length and a seeded
//! stream). No clock and no socket here: times are offsets from the link's start, so the rules
//! are tested without a network (and proptested).
//!
//! The order of the steps for one packet arriving at `now`:
//! 1. **Loss**: dropped with probability `loss` (a draw from the direction's ChaCha8 stream,
//!    seeded by the link's seed and the direction). Independent per packet (Bernoulli).
//! 2. **Rate** (optional): the packet is serialized at `rate` bits/s behind the ones before it;
//!    one that would wait longer than `queue_limit` in that queue is dropped (tail drop).
//! 3. **Delay and jitter**: it leaves `delay + U(−jitter, +jitter)` (clamped at 0) after it was
//!    serialized, **but never before the packet ahead of it** (FIFO): jitter delays a packet and
//!    the ones queued behind it, as a real queue does; it never reorders. Because of that clamp
//!    the mean delay with jitter is a little above `delay` when packets come faster than the
//!    jitter's spread.
//!
//! Two draws are taken for every packet (loss, jitter) whatever the settings, so the fate of the
//! n-th packet depends only on the seed, n, and the times: the same traffic gives the same
//! drops.

use std::time::Duration;

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

/// The settings of one direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// One-way delay. Example: 50 ms (a 100 ms round trip when both directions have it).
    pub delay: Duration,
    /// Each packet's delay is `delay` plus a uniform draw in `[−jitter, +jitter]`.
    pub jitter: Duration,
    /// Probability that a packet is lost, in `[0, 1]`. Example: 0.02.
    pub loss: f64,
    /// Bottleneck rate, bits per second (`None`: unlimited).
    pub rate_bps: Option<u64>,
    /// With a rate: a packet that would wait longer than this to be serialized is dropped.
    pub queue_limit: Duration,
}

/// The default queue bound with a rate limit: a common home router's buffer at a few Mbit/s.
pub const DEFAULT_QUEUE_LIMIT: Duration = Duration::from_millis(200);

impl Shape {
    /// A perfect link (no delay, loss or limit).
    #[must_use]
    pub const fn ideal() -> Self {
        Self {
            delay: Duration::ZERO,
            jitter: Duration::ZERO,
            loss: 0.0,
            rate_bps: None,
            queue_limit: DEFAULT_QUEUE_LIMIT,
        }
    }

    /// This shape with a one-way `delay`, `jitter` and `loss`.
    #[must_use]
    pub const fn with(delay: Duration, jitter: Duration, loss: f64) -> Self {
        Self {
            delay,
            jitter,
            loss,
            ..Self::ideal()
        }
    }
}

/// Why a packet did not get through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Drop {
    /// The random loss draw.
    Loss,
    /// The rate limiter's queue was full.
    Queue,
}

/// The decision for one packet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Deliver at this offset from the link's start.
    Release(Duration),
    /// Drop it.
    Dropped(Drop),
}

/// One direction's state: the seeded stream, the last release time (FIFO) and when the
/// bottleneck is free again.
#[derive(Clone, Debug)]
pub struct DelayLine {
    shape: Shape,
    rng: ChaCha8Rng,
    last_release: Duration,
    link_free: Duration,
}

/// A uniform draw in `[0, 1)` from 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    // 53 bits fit an f64's mantissa exactly.
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl DelayLine {
    /// A direction with `shape`, its stream seeded by `seed` (each direction gets its own seed).
    #[must_use]
    pub fn new(shape: Shape, seed: u64) -> Self {
        Self {
            shape,
            rng: ChaCha8Rng::seed_from_u64(seed),
            last_release: Duration::ZERO,
            link_free: Duration::ZERO,
        }
    }

    /// The settings.
    #[must_use]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The fate of a packet of `len` bytes arriving at `now` (offset from the link's start;
    /// calls come in order of `now`).
    pub fn admit(&mut self, now: Duration, len: usize) -> Verdict {
        let lose = unit(&mut self.rng);
        let jitter = unit(&mut self.rng) * 2.0 - 1.0;
        if lose < self.shape.loss {
            return Verdict::Dropped(Drop::Loss);
        }
        let mut sent = now;
        if let Some(rate) = self.shape.rate_bps.filter(|&r| r > 0) {
            let start = self.link_free.max(now);
            if start - now > self.shape.queue_limit {
                return Verdict::Dropped(Drop::Queue);
            }
            // Bits over bits per second; a packet is at most 64 KiB.
            let tx = Duration::from_secs_f64(len as f64 * 8.0 / rate as f64);
            self.link_free = start + tx;
            sent = self.link_free;
        }
        let delay = self.shape.delay.as_secs_f64() + jitter * self.shape.jitter.as_secs_f64();
        let release = (sent + Duration::from_secs_f64(delay.max(0.0))).max(self.last_release);
        self.last_release = release;
        Verdict::Release(release)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn fixed_delay_without_jitter_is_exact() {
        let mut line = DelayLine::new(Shape::with(50 * MS, Duration::ZERO, 0.0), 1);
        for i in 0..100u32 {
            let now = i * 7 * MS;
            assert_eq!(line.admit(now, 100), Verdict::Release(now + 50 * MS));
        }
    }

    #[test]
    fn rate_serializes_and_tail_drops() {
        // 1 Mbit/s: a 1250-byte packet takes 10 ms; the queue holds 30 ms.
        let shape = Shape {
            rate_bps: Some(1_000_000),
            queue_limit: 30 * MS,
            ..Shape::ideal()
        };
        let mut line = DelayLine::new(shape, 1);
        let got: Vec<Verdict> = (0..6).map(|_| line.admit(Duration::ZERO, 1250)).collect();
        let ms = |n: u64| Verdict::Release(Duration::from_millis(n));
        assert_eq!(
            got,
            vec![
                ms(10),
                ms(20),
                ms(30),
                ms(40),
                Verdict::Dropped(Drop::Queue),
                Verdict::Dropped(Drop::Queue)
            ]
        );
    }

    #[test]
    fn same_seed_same_fate() {
        let shape = Shape::with(20 * MS, 10 * MS, 0.3);
        let run = |seed| {
            let mut line = DelayLine::new(shape, seed);
            (0..500u32)
                .map(|i| line.admit(i * MS, 60))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }

    proptest! {
        /// FIFO, within delay ± jitter unless held behind the packet ahead, never early.
        #[test]
        fn releases_in_order_and_within_jitter(
            gaps in proptest::collection::vec(0u64..20_000, 1..300),
            delay_us in 0u64..200_000,
            jitter_us in 0u64..20_000,
            seed in any::<u64>(),
        ) {
            let delay = Duration::from_micros(delay_us);
            let jitter = Duration::from_micros(jitter_us);
            let mut line = DelayLine::new(Shape::with(delay, jitter, 0.0), seed);
            let mut now = Duration::ZERO;
            let mut last = Duration::ZERO;
            for g in gaps {
                now += Duration::from_micros(g);
                let Verdict::Release(at) = line.admit(now, 100) else {
                    panic!("no loss configured");
                };
                prop_assert!(at >= last);
                let earliest = now + delay.saturating_sub(jitter);
                let latest = (now + delay + jitter).max(last);
                prop_assert!(at + Duration::from_nanos(1) >= earliest);
                prop_assert!(at <= latest + Duration::from_nanos(1));
                last = at;
            }
        }

        /// The loss fraction of 4000 packets is within 5 binomial standard deviations (a false
        /// failure in about 1 in 10⁶ cases).
        #[test]
        fn loss_fraction_matches(loss in 0.0f64..0.5, seed in any::<u64>()) {
            let n = 4000u32;
            let mut line = DelayLine::new(Shape::with(Duration::ZERO, Duration::ZERO, loss), seed);
            let lost = (0..n)
                .filter(|&i| matches!(line.admit(i * MS, 100), Verdict::Dropped(Drop::Loss)))
                .count() as f64;
            let sd = (f64::from(n) * loss * (1.0 - loss)).sqrt();
            prop_assert!((lost - f64::from(n) * loss).abs() <= 5.0 * sd + 1.0);
        }
    }
}
