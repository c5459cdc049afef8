//! The figures a player feels, measured by a bot as it plays ([`Feel`], summed up in
//! [`FeelFigures`]):
//!
//! - **Snapshot gaps**: the time between complete tables arriving (p50, p99, max).
//! - **Held frames**: virtual render frames at 60 Hz (the bot's input tick) at which the newest
//!   table is older than the tick the browser would draw remote entities at — nothing to
//!   interpolate to, so it extrapolates or holds. The drawn tick is the client's:
//!   arrival time − [`render_delay_ticks`] (kappa-proto's `RENDER_DELAY_INTERVALS` and
//!   `MAX_RENDER_DELAY_MS`, the constants the browser's `defaultDelayTicks` uses), and arrival
//!   time is the browser's arrival clock (session.ts `arrivalTime`, a `ServerClock` fed every
//!   table at age 0): the moving mean of `snapshot tick − arrival time` with kappa-proto's
//!   `ARRIVAL_CLOCK_GAIN` (reset past `CLOCK_SNAP_TICKS`), the same filter. No round-trip
//!   term: the path's one-way delay is behind the drawn tick already, and the delay is the
//!   margin for loss and jitter.
//! - **Own-ship correction**: the browser predicts its ship from the newest own reference by
//!   re-simulating the inputs it sent (match-view.ts `predictOwn`); when a table brings a new
//!   reference, the prediction for the client's time moves. Here the same re-simulation is done
//!   with kappa-net's [`Predictor`] (one ship step per tick with that tick's buttons, the tick's
//!   own input stepping into it, as the browser does) from the old and the new reference, and
//!   the distance between the two (metric units) is one sample.
//! - **Input to effect**: a change of buttons, from the tick it was first sent for to the first
//!   table whose own reference carries those buttons with an anchor at or after that tick
//!   (minus one: the tick whose step the input drives). A change overtaken by a later one before
//!   it showed is counted as superseded, one not seen within [`EFFECT_TIMEOUT`] (or pressed
//!   while the ship is down) as unresolved.
//! - **Bytes per second** downstream, from the bot's message bytes (the caller divides).

use std::collections::{BTreeMap, VecDeque};
use std::time::{Duration, Instant};

use kappa_net::{Predicted, Predictor, RefBody, Reference, Table};
use kappa_proto::consts::{
    ARRIVAL_CLOCK_GAIN, CLOCK_SNAP_TICKS, MAX_RENDER_DELAY_MS, RENDER_DELAY_INTERVALS,
    SPECTATOR_BATCH,
};
use serde::{Deserialize, Serialize};

use crate::inputs::TICK_RATE;

/// A button change not seen in a table for this long is given up (a dead ship, a lost race).
pub const EFFECT_TIMEOUT: Duration = Duration::from_secs(2);
/// Inputs remembered for the re-simulation, ticks (10 s).
const HISTORY_TICKS: u64 = 600;
/// The longest re-simulation, ticks (the browser's `MAX_OWN_STEPS`).
const MAX_OWN_STEPS: u64 = 600;

/// The browser's remote delay in ticks (net/delay.ts `defaultDelayTicks`, the same formula
/// over the same constants): `RENDER_DELAY_INTERVALS` snapshot intervals, at most
/// `MAX_RENDER_DELAY_MS`, and for a spectator `SPECTATOR_BATCH − 1` intervals more.
#[must_use]
pub fn render_delay_ticks(spectator: bool, interval: u64) -> f64 {
    let tick_ms = 1000.0 / TICK_RATE as f64;
    let player = (f64::from(RENDER_DELAY_INTERVALS) * interval as f64)
        .min(f64::from(MAX_RENDER_DELAY_MS) / tick_ms);
    if spectator {
        player + (SPECTATOR_BATCH - 1) as f64 * interval as f64
    } else {
        player
    }
}

/// p-quantile of a sorted slice (nearest rank), `None` when empty.
#[must_use]
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    // Rounded rank in 0..len.
    let i = ((sorted.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    sorted.get(i).copied()
}

#[derive(Clone, Copy, Debug)]
struct Own {
    id: u32,
    reference: Reference,
    /// The table tick the base state is for.
    tick: u64,
    base: Predicted,
}

#[derive(Clone, Copy, Debug)]
struct Change {
    tick: u64,
    buttons: u8,
    at: Instant,
}

/// A bot's running record; see the module comment.
#[derive(Clone, Debug)]
pub struct Feel {
    delay_ticks: f64,
    epoch: Instant,
    last_table_at: Option<Instant>,
    newest_tick: Option<u64>,
    /// The arrival clock's offset, ticks: the moving mean of `tick − arrival · TICK_RATE`
    /// (`None` before the first table).
    arrival: Option<f64>,
    gaps_ms: Vec<f64>,
    frames: u64,
    held: u64,
    own: Option<Own>,
    corrections: Vec<f64>,
    history: BTreeMap<u64, u8>,
    newest_input: Option<u64>,
    buttons: u8,
    pending: VecDeque<Change>,
    latencies_ms: Vec<f64>,
    superseded: u64,
    unresolved: u64,
}

/// The figures of one bot (or of several, merged).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FeelFigures {
    /// Tables received (gaps are between them).
    pub tables: u64,
    /// Snapshot inter-arrival gap, ms.
    pub gap_p50_ms: Option<f64>,
    /// p99 of the gap, ms.
    pub gap_p99_ms: Option<f64>,
    /// The longest gap, ms.
    pub gap_max_ms: Option<f64>,
    /// Virtual 60 Hz frames counted (after the first table and round trip).
    pub frames: u64,
    /// Frames with nothing to interpolate to.
    pub held_frames: u64,
    /// `held_frames / frames`.
    pub held_fraction: Option<f64>,
    /// Own-ship corrections measured.
    pub corrections: u64,
    /// p99 of the own-ship correction, metric units.
    pub correction_p99: Option<f64>,
    /// The largest correction, metric units.
    pub correction_max: Option<f64>,
    /// Button changes whose effect was seen.
    pub effects: u64,
    /// Input-to-effect latency p50, ms.
    pub effect_p50_ms: Option<f64>,
    /// p99, ms.
    pub effect_p99_ms: Option<f64>,
    /// Changes overtaken by a later one before they showed.
    pub effects_superseded: u64,
    /// Changes never seen within [`EFFECT_TIMEOUT`].
    pub effects_unresolved: u64,
}

impl Feel {
    /// For a session (a spectator or not) with `interval` ticks between snapshots.
    #[must_use]
    pub fn new(spectator: bool, interval: u64) -> Self {
        Self {
            delay_ticks: render_delay_ticks(spectator, interval),
            epoch: Instant::now(),
            last_table_at: None,
            newest_tick: None,
            arrival: None,
            gaps_ms: Vec::new(),
            frames: 0,
            held: 0,
            own: None,
            corrections: Vec::new(),
            history: BTreeMap::new(),
            newest_input: None,
            buttons: 0,
            pending: VecDeque::new(),
            latencies_ms: Vec::new(),
            superseded: 0,
            unresolved: 0,
        }
    }

    fn ticks_at(&self, t: Instant) -> f64 {
        t.saturating_duration_since(self.epoch).as_secs_f64() * TICK_RATE as f64
    }

    /// A virtual render frame at `now` (none is counted before the first table).
    pub fn on_frame(&mut self, now: Instant) {
        let (Some(newest), Some(env)) = (self.newest_tick, self.arrival) else {
            return;
        };
        let arrival = env + self.ticks_at(now);
        self.frames += 1;
        // Ticks as f64: exact for any tick count a match reaches.
        if (newest as f64) < arrival - self.delay_ticks {
            self.held += 1;
        }
    }

    /// The inputs up to `target` are scheduled now with `buttons` (the ticks after the newest
    /// one scheduled before, as [`crate::InputQueue::schedule`] fills them).
    pub fn on_input(&mut self, target: u64, buttons: u8, now: Instant) {
        let first = self.newest_input.map_or(target, |n| n + 1);
        if first > target {
            return;
        }
        for k in first..=target {
            self.history.insert(k, buttons);
        }
        self.newest_input = Some(target);
        if buttons != self.buttons {
            self.pending.push_back(Change {
                tick: first,
                buttons,
                at: now,
            });
        }
        self.buttons = buttons;
        let keep = target.saturating_sub(HISTORY_TICKS);
        while self
            .history
            .first_key_value()
            .is_some_and(|(&k, _)| k < keep)
        {
            self.history.pop_first();
        }
        while self
            .pending
            .front()
            .is_some_and(|c| now - c.at > EFFECT_TIMEOUT)
        {
            self.pending.pop_front();
            self.unresolved += 1;
        }
    }

    fn buttons_for(&self, tick: u64, fallback: u8) -> u8 {
        if let Some(&b) = self.history.get(&tick) {
            return b;
        }
        match self.newest_input {
            Some(n) if tick > n => self.buttons,
            _ => fallback,
        }
    }

    /// The own ship from `base` (at `from`) to `to`, a ship step per tick with that tick's
    /// buttons.
    fn simulate(
        &self,
        p: &Predictor,
        r: &Reference,
        from: u64,
        base: Predicted,
        to: u64,
    ) -> Predicted {
        let RefBody::Ship { buttons: held, .. } = r.body else {
            return base;
        };
        let mut s = base;
        let end = to.min(from + MAX_OWN_STEPS);
        for k in from + 1..=end {
            let mut step = *r;
            if let RefBody::Ship { buttons, .. } = &mut step.body {
                *buttons = self.buttons_for(k, held);
            }
            s = p.advance_ship(&step, s, 1);
        }
        s
    }

    /// A complete table arrived at `now`; `slot` is ours (`None`: a spectator), `client_tick`
    /// the tick our inputs are for now (the browser draws its own ship there).
    pub fn on_table(
        &mut self,
        table: &Table,
        p: &Predictor,
        slot: Option<u8>,
        client_tick: u64,
        now: Instant,
    ) {
        if let Some(at) = self.last_table_at {
            self.gaps_ms
                .push(now.saturating_duration_since(at).as_secs_f64() * 1e3);
        }
        self.last_table_at = Some(now);
        self.newest_tick = Some(self.newest_tick.map_or(table.tick, |t| t.max(table.tick)));
        let sample = table.tick as f64 - self.ticks_at(now);
        self.arrival = Some(match self.arrival {
            Some(a) if (sample - a).abs() <= f64::from(CLOCK_SNAP_TICKS) => {
                a + ARRIVAL_CLOCK_GAIN * (sample - a)
            }
            _ => sample,
        });
        let Some(slot) = slot else {
            return;
        };
        let mine = table.entities.iter().find_map(|(&id, r)| match r.body {
            RefBody::Ship { slot: s, .. } if s == slot => Some((id, *r)),
            _ => None,
        });
        let Some((id, r)) = mine else {
            // No ship (down, respawning): what was pressed meanwhile has no effect to see.
            self.own = None;
            self.unresolved += self.pending.len() as u64;
            self.pending.clear();
            return;
        };
        let base = p.predict(&r, table.tick);
        if let Some(old) = self.own
            && old.id == id
            && old.reference != r
        {
            let to = client_tick.max(table.tick);
            let before = self.simulate(p, &old.reference, old.tick, old.base, to);
            let after = self.simulate(p, &r, table.tick, base, to);
            let d = p
                .surface()
                .distance_reduced(before.pose.position(), after.pose.position());
            if d.is_finite() {
                self.corrections.push(d);
            }
        }
        self.own = Some(Own {
            id,
            reference: r,
            tick: table.tick,
            base,
        });
        if let RefBody::Ship { buttons, .. } = r.body {
            let shown = self
                .pending
                .iter()
                .rposition(|c| c.buttons == buttons && r.anchor + 1 >= c.tick);
            if let Some(i) = shown {
                self.superseded += i as u64;
                let c = self.pending[i];
                self.latencies_ms
                    .push(now.saturating_duration_since(c.at).as_secs_f64() * 1e3);
                self.pending.drain(..=i);
            }
        }
    }

    /// The figures so far.
    #[must_use]
    pub fn figures(&self) -> FeelFigures {
        FeelFigures::from_samples(&[self])
    }
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

impl FeelFigures {
    /// The figures over all samples of several bots (quantiles of the pooled samples).
    #[must_use]
    pub fn from_samples(bots: &[&Feel]) -> Self {
        let gaps = sorted(
            bots.iter()
                .flat_map(|b| b.gaps_ms.iter().copied())
                .collect(),
        );
        let corr = sorted(
            bots.iter()
                .flat_map(|b| b.corrections.iter().copied())
                .collect(),
        );
        let lat = sorted(
            bots.iter()
                .flat_map(|b| b.latencies_ms.iter().copied())
                .collect(),
        );
        let frames: u64 = bots.iter().map(|b| b.frames).sum();
        let held: u64 = bots.iter().map(|b| b.held).sum();
        Self {
            tables: bots
                .iter()
                .map(|b| b.gaps_ms.len() as u64 + u64::from(b.last_table_at.is_some()))
                .sum(),
            gap_p50_ms: quantile(&gaps, 0.5),
            gap_p99_ms: quantile(&gaps, 0.99),
            gap_max_ms: gaps.last().copied(),
            frames,
            held_frames: held,
            held_fraction: (frames > 0).then(|| held as f64 / frames as f64),
            corrections: corr.len() as u64,
            correction_p99: quantile(&corr, 0.99),
            correction_max: corr.last().copied(),
            effects: lat.len() as u64,
            effect_p50_ms: quantile(&lat, 0.5),
            effect_p99_ms: quantile(&lat, 0.99),
            effects_superseded: bots.iter().map(|b| b.superseded).sum(),
            effects_unresolved: bots.iter().map(|b| b.unresolved).sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_is_the_browsers() {
        // 30 Hz snapshots: 3 intervals of 2 ticks = 6 ticks (100 ms, the cap); a spectator 4 more.
        assert_eq!(render_delay_ticks(false, 2), 6.0);
        assert_eq!(render_delay_ticks(true, 2), 10.0);
        // 10 Hz: 3 × 6 = 18 ticks, capped at 100 ms = 6 ticks.
        assert_eq!(render_delay_ticks(false, 6), 6.0);
    }

    #[test]
    fn quantiles_by_nearest_rank() {
        let v: Vec<f64> = (0..=100).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), Some(50.0));
        assert_eq!(quantile(&v, 0.99), Some(99.0));
        assert_eq!(quantile(&[], 0.5), None);
    }

    fn table(tick: u64) -> Table {
        Table {
            tick,
            ..Table::default()
        }
    }

    #[test]
    fn frames_past_the_newest_table_are_held() {
        let p = Predictor::new(kappa_geom::SurfaceKind::Torus, 2);
        let mut f = Feel::new(false, 2);
        let t0 = f.epoch;
        let tick = Duration::from_nanos(1_000_000_000 / TICK_RATE);
        // Tables every 2 ticks arriving on time; frames every tick; zero round trip.
        for i in 0..60u32 {
            let now = t0 + tick * i;
            if i % 2 == 0 {
                f.on_table(&table(1000 + u64::from(i)), &p, None, 0, now);
            }
            f.on_frame(now);
        }
        assert_eq!(f.figures().held_frames, 0);
        // Then the stream stops: after the 6-tick delay every frame is held.
        for i in 60..120u32 {
            f.on_frame(t0 + tick * i);
        }
        let fig = f.figures();
        assert_eq!(fig.frames, 120);
        assert!((53..=55).contains(&fig.held_frames), "{fig:?}");
        let gap = fig.gap_p50_ms.unwrap_or(0.0);
        assert!((gap - 33.33).abs() < 0.1, "{gap}");
    }

    #[test]
    fn a_long_path_holds_no_frame_but_a_gap_longer_than_the_delay_does() {
        // Tables every 2 ticks, each arriving 9 ticks (150 ms) after its tick plus 0–1 tick of
        // jitter: drawn behind the arrival clock, every frame has a table to interpolate to.
        let p = Predictor::new(kappa_geom::SurfaceKind::Torus, 2);
        let mut f = Feel::new(false, 2);
        let t0 = f.epoch;
        let tick = Duration::from_nanos(1_000_000_000 / TICK_RATE);
        let mut arrivals: Vec<(u32, u64)> = (0..300u32)
            .step_by(2)
            .map(|i| (i + 9 + (i * 7919) % 2, 1000 + u64::from(i)))
            .collect();
        arrivals.sort_unstable();
        let mut next = arrivals.iter().peekable();
        for i in 0..300u32 {
            let now = t0 + tick * i;
            while let Some(&&(at, t)) = next.peek()
                && at <= i
            {
                f.on_table(&table(t), &p, None, 0, now);
                next.next();
            }
            f.on_frame(now);
        }
        let fig = f.figures();
        assert!(fig.frames > 280, "{fig:?}");
        assert_eq!(fig.held_frames, 0, "{fig:?}");
        // A 10-tick hole (5 tables lost) is longer than the 6-tick delay: some frames are held.
        let mut g = Feel::new(false, 2);
        for i in 0..120u32 {
            let now = t0 + tick * i;
            if i % 2 == 0 && !(60..70).contains(&i) {
                g.on_table(&table(1000 + u64::from(i)), &p, None, 0, now);
            }
            g.on_frame(now);
        }
        let held = g.figures().held_frames;
        assert!((3..=6).contains(&held), "{held}");
    }
}
