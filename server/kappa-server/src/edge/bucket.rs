//! A token bucket, sans IO: time is an argument. The per-client rate limits (match creation,
//! lobby polling) and the refusal log's own rate are each one of these.

use std::time::{Duration, Instant};

/// How fast a bucket fills and how much it holds. `burst == 0` turns the limit off.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rate {
    /// Tokens a full bucket holds: requests allowed at once after a quiet spell.
    pub burst: u32,
    /// Tokens added per minute.
    pub per_minute: u32,
}

impl Rate {
    /// `burst` at once, then `per_minute`.
    #[must_use]
    pub const fn new(burst: u32, per_minute: u32) -> Self {
        Self { burst, per_minute }
    }

    /// Whether this rate limits anything.
    #[must_use]
    pub const fn is_off(self) -> bool {
        self.burst == 0
    }

    /// How long an empty bucket takes to fill up (after this long unused, a bucket is full and
    /// forgetting it loses nothing). `None` if it never refills.
    #[must_use]
    pub fn refill_time(self) -> Option<Duration> {
        (self.per_minute > 0).then(|| {
            Duration::from_secs_f64(60.0 * f64::from(self.burst) / f64::from(self.per_minute))
        })
    }
}

/// A token bucket: starts full, refills continuously, one token per request.
#[derive(Clone, Copy, Debug)]
pub struct Bucket {
    tokens: f64,
    at: Instant,
}

impl Bucket {
    /// A full bucket at `now`.
    #[must_use]
    pub fn full(rate: Rate, now: Instant) -> Self {
        Self {
            tokens: f64::from(rate.burst),
            at: now,
        }
    }

    fn refill(&mut self, rate: Rate, now: Instant) {
        let dt = now.saturating_duration_since(self.at).as_secs_f64();
        self.tokens =
            (self.tokens + dt * f64::from(rate.per_minute) / 60.0).min(f64::from(rate.burst));
        self.at = now;
    }

    /// Take a token at `now`; if there is none, how long until there is one (`Err`). A rate
    /// that is off always allows; one that never refills answers an hour once empty.
    pub fn try_take(&mut self, rate: Rate, now: Instant) -> Result<(), Duration> {
        if rate.is_off() {
            return Ok(());
        }
        self.refill(rate, now);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            return Ok(());
        }
        if rate.per_minute == 0 {
            return Err(Duration::from_secs(3600));
        }
        let missing = 1.0 - self.tokens;
        Err(Duration::from_secs_f64(
            missing * 60.0 / f64::from(rate.per_minute),
        ))
    }

    /// Whether the bucket is full at `now` (forgetting it changes nothing).
    #[must_use]
    pub fn is_full(&self, rate: Rate, now: Instant) -> bool {
        let mut b = *self;
        b.refill(rate, now);
        b.tokens >= f64::from(rate.burst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn burst_then_rate() {
        let rate = Rate::new(3, 60); // one a second
        let t0 = Instant::now();
        let mut b = Bucket::full(rate, t0);
        for _ in 0..3 {
            assert_eq!(b.try_take(rate, t0), Ok(()));
        }
        let wait = b.try_take(rate, t0).expect_err("empty after the burst");
        assert!((wait.as_secs_f64() - 1.0).abs() < 1e-9, "{wait:?}");
        // Half a second later: half a token, half a second to wait.
        let wait = b
            .try_take(rate, t0 + Duration::from_millis(500))
            .expect_err("half a token");
        assert!((wait.as_secs_f64() - 0.5).abs() < 1e-6, "{wait:?}");
        assert_eq!(b.try_take(rate, t0 + Duration::from_secs(1)), Ok(()));
        assert!(!b.is_full(rate, t0 + Duration::from_secs(2)));
        assert!(b.is_full(rate, t0 + Duration::from_secs(4)));
        // Never more than the burst, however long the quiet spell.
        let late = t0 + Duration::from_secs(3600);
        for _ in 0..3 {
            assert_eq!(b.try_take(rate, late), Ok(()));
        }
        assert!(b.try_take(rate, late).is_err());
    }

    #[test]
    fn off_and_never_refilling() {
        let t0 = Instant::now();
        let off = Rate::new(0, 0);
        let mut b = Bucket::full(off, t0);
        for _ in 0..1000 {
            assert_eq!(b.try_take(off, t0), Ok(()));
        }
        let once = Rate::new(1, 0);
        let mut b = Bucket::full(once, t0);
        assert_eq!(b.try_take(once, t0), Ok(()));
        assert_eq!(
            b.try_take(once, t0 + Duration::from_secs(86_400)),
            Err(Duration::from_secs(3600))
        );
        assert_eq!(once.refill_time(), None);
        assert_eq!(
            Rate::new(10, 60).refill_time(),
            Some(Duration::from_secs(10))
        );
    }
}
