//! The server side (SPEC §4.2, §6): a [`Publisher`] keeps a match's reference table up to date
//! from a `kappa_sim::World`, re-issuing a reference only when the truth leaves its prediction,
//! keeps the recent tables, and encodes keyframes and deltas against any baseline it holds.

use std::collections::{BTreeMap, VecDeque};
use std::sync::Arc;

use kappa_geom::{Complex, Isometry, SurfaceKind};
use kappa_proto::consts::{KEYFRAME_BASELINE, MAX_REF_AGE_SNAPSHOTS, REF_TOLERANCE};
use kappa_proto::error::EncodeError;
use kappa_proto::quant::quantize_speed;
use kappa_proto::snapshot::{PlayerRecord, RockSize, SnapshotHeader};
use kappa_sim::{Buttons, EntityKind, RoundPhase, World};

use crate::predict::{Predicted, Predictor};
use crate::quant::quantize_ship_velocity;
use crate::records::{Sections, table_crc};
use crate::table::{HISTORY, RefBody, Reference, Table};

/// A new reference is issued when the predicted heading is off by more than this, rad (≈ 2.7
/// quantization steps of 2π/2048).
pub const HEADING_TOLERANCE: f64 = 8e-3;
/// A new ship reference is issued when the predicted body velocity is off by more than this,
/// metric units/s.
pub const VELOCITY_TOLERANCE: f64 = 2e-3;
/// [`REF_TOLERANCE`] plus the slack of one quantization step, for tests that compare predictions
/// with the truth.
pub const REF_TOLERANCE_FOR_TESTS: f64 = REF_TOLERANCE + 1e-4;

/// Keeps a match's reference table up to date and encodes snapshots (server side).
#[derive(Debug)]
pub struct Publisher {
    predictor: Predictor,
    current: Table,
    /// Each ship reference's prediction at the last published tick, so that checking it costs
    /// one step per interval instead of re-running every tick since its anchor.
    ship_predictions: BTreeMap<u32, (Reference, u64, Predicted)>,
    history: VecDeque<Arc<Table>>,
    /// References re-issued since creation (a measure of prediction quality).
    pub reissued: u64,
}

impl Publisher {
    /// For a match on `surface` with a snapshot every `interval` ticks.
    #[must_use]
    pub fn new(surface: SurfaceKind, interval: u64) -> Self {
        Self {
            predictor: Predictor::new(surface, interval),
            current: Table::default(),
            ship_predictions: BTreeMap::new(),
            history: VecDeque::with_capacity(HISTORY),
            reissued: 0,
        }
    }

    /// The predictor.
    #[must_use]
    pub fn predictor(&self) -> &Predictor {
        &self.predictor
    }

    /// The newest table.
    #[must_use]
    pub fn latest(&self) -> Option<&Arc<Table>> {
        self.history.back()
    }

    /// The table of snapshot tick `tick`, if still held.
    #[must_use]
    pub fn table_at(&self, tick: u64) -> Option<&Arc<Table>> {
        // Ticks are ascending: binary search.
        let i = self.history.partition_point(|t| t.tick < tick);
        self.history.get(i).filter(|t| t.tick == tick)
    }

    /// Bring the table to `tick` from `world` (after its step for that tick); `buttons[slot]` are
    /// the buttons each player's ship holds from this tick on while a round is played (a results
    /// phase ignores every input: its references hold none, SPEC §4.3).
    pub fn publish(&mut self, tick: u64, world: &World, buttons: &[Buttons; 16]) -> Arc<Table> {
        let p = &self.predictor;
        let max_age = u64::from(MAX_REF_AGE_SNAPSHOTS) * p.interval();
        let mut next = BTreeMap::new();
        let mut predictions = BTreeMap::new();
        let mut reissued = 0;
        // A results phase ignores every input (the field drifts on): the ships hold no buttons.
        let none = [Buttons::NONE; 16];
        let buttons = if world.round().phase == RoundPhase::Playing {
            buttons
        } else {
            &none
        };
        for e in world.entities() {
            let id = e.id.0;
            let truth = self.truth(&e, buttons, tick);
            let keep = self.current.entities.get(&id).copied().filter(|old| {
                if tick - old.anchor >= max_age {
                    return false;
                }
                let pred = self.prediction_at(id, old, tick);
                if matches!(old.body, RefBody::Ship { .. }) {
                    predictions.insert(id, (*old, tick, pred));
                }
                self.still_valid(old, &truth, pred)
            });
            let r = keep.unwrap_or_else(|| {
                reissued += 1;
                truth.reference
            });
            next.insert(id, r);
        }
        self.reissued += reissued;
        let players = world
            .players()
            .map(|pv| {
                (
                    pv.id.get(),
                    PlayerRecord {
                        slot: pv.id.get(),
                        lives: pv.lives.min(7),
                        alive: pv.ship.is_some(),
                        score: pv.score,
                    },
                )
            })
            .collect();
        let mut table = Table {
            tick,
            entities: next,
            players,
            crc: 0,
        };
        // The publisher built every value from quantizers that clamp to the wire's ranges.
        table.crc = table_crc(p, &table).expect("published references are encodable");
        self.current = table.clone();
        self.ship_predictions = predictions;
        let table = Arc::new(table);
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(table.clone());
        table
    }

    fn truth(&self, e: &kappa_sim::EntityView, buttons: &[Buttons; 16], tick: u64) -> Truth {
        let p = &self.predictor;
        let k = p.surface().kappa;
        match e.kind {
            EntityKind::Ship => {
                let slot = e.owner.map_or(0, |o| o.get());
                let b = buttons
                    .get(usize::from(slot))
                    .copied()
                    .unwrap_or(Buttons::NONE);
                let (ux, uy) = quantize_ship_velocity(e.velocity.v);
                Truth {
                    pose: e.pose,
                    velocity: e.velocity.v,
                    reference: Reference {
                        anchor: 0,
                        pose: p.quantize(e.pose),
                        body: RefBody::Ship {
                            slot,
                            flags: u8::from(e.invulnerable_ticks > 0),
                            buttons: b.bits(),
                            ux,
                            uy,
                        },
                    },
                }
            }
            EntityKind::Rock(_) | EntityKind::Bullet => {
                // Turn the body frame so that the velocity is along the heading.
                let v = e.velocity.v;
                let speed = v.abs();
                let pose = if speed > 0.0 {
                    e.pose.compose(k, Isometry::rotation(v.arg()))
                } else {
                    e.pose
                };
                let qs = quantize_speed(speed);
                let body = match e.kind {
                    EntityKind::Rock(size) => RefBody::Rock {
                        size: match size {
                            kappa_sim::RockSize::Small => RockSize::Small,
                            kappa_sim::RockSize::Medium => RockSize::Medium,
                            kappa_sim::RockSize::Large => RockSize::Large,
                        },
                        speed: qs,
                    },
                    _ => RefBody::Bullet {
                        owner: e.owner.map_or(0, |o| o.get()),
                        speed: qs,
                    },
                };
                Truth {
                    pose,
                    velocity: Complex::real(speed),
                    reference: Reference {
                        anchor: 0,
                        pose: p.quantize(pose),
                        body,
                    },
                }
            }
        }
        .anchored_at(tick)
    }

    /// `old`'s prediction at `tick`, stepped on from the cached one when there is one.
    fn prediction_at(&self, id: u32, old: &Reference, tick: u64) -> Predicted {
        match self.ship_predictions.get(&id) {
            Some((r, at, pred)) if r == old && *at <= tick => {
                self.predictor.advance_ship(old, *pred, tick - at)
            }
            _ => self.predictor.predict(old, tick),
        }
    }

    /// Whether `old`, predicted as `pred`, still matches `truth` within the tolerances.
    fn still_valid(&self, old: &Reference, truth: &Truth, pred: Predicted) -> bool {
        let p = &self.predictor;
        // Kind-specific fields that the prediction does not produce must match exactly.
        let same_fields = match (old.body, truth.reference.body) {
            (
                RefBody::Ship {
                    slot: a,
                    flags: fa,
                    buttons: ba,
                    ..
                },
                RefBody::Ship {
                    slot: b,
                    flags: fb,
                    buttons: bb,
                    ..
                },
            ) => a == b && fa == fb && ba == bb,
            (RefBody::Rock { size: a, speed: sa }, RefBody::Rock { size: b, speed: sb }) => {
                a == b && sa == sb
            }
            (
                RefBody::Bullet {
                    owner: a,
                    speed: sa,
                },
                RefBody::Bullet {
                    owner: b,
                    speed: sb,
                },
            ) => a == b && sa == sb,
            _ => false,
        };
        if !same_fields {
            return false;
        }
        if pred.pose.parity != truth.pose.parity {
            return false;
        }
        let d = p
            .surface()
            .distance_reduced(pred.pose.position(), truth.pose.position());
        let dh = kappa_geom::wrap_angle(pred.pose.heading() - truth.pose.heading()).abs();
        let dv = (pred.velocity - truth.velocity).abs();
        d <= REF_TOLERANCE && dh <= HEADING_TOLERANCE && dv <= VELOCITY_TOLERANCE
    }

    /// Encode the newest table as a keyframe (`baseline = None`) or a delta against the table of
    /// snapshot tick `baseline`, in parts of at most `MAX_SERVER_MESSAGE_BYTES`. Falls back to a
    /// keyframe when the baseline is no longer held.
    ///
    /// # Errors
    /// If a value cannot be encoded (a bug of the publisher).
    pub fn encode(
        &self,
        baseline: Option<u64>,
        hash: Option<u64>,
        input_ack: u32,
    ) -> Result<Vec<Vec<u8>>, EncodeError> {
        let Some(table) = self.history.back() else {
            return Ok(Vec::new());
        };
        let base = baseline
            .and_then(|b| self.table_at(b))
            .filter(|b| b.tick < table.tick);
        let p = &self.predictor;
        let mut s = Sections::default();
        for (&id, r) in &table.entities {
            let old = base.and_then(|b| b.entities.get(&id));
            if old == Some(r) {
                continue;
            }
            s.push(p, id, r, table.tick, old);
        }
        if let Some(b) = base {
            s.removed = b
                .entities
                .keys()
                .filter(|id| !table.entities.contains_key(id))
                .copied()
                .collect();
        }
        s.players = table
            .players
            .values()
            .filter(|pr| base.is_none_or(|b| b.players.get(&pr.slot) != Some(pr)))
            .copied()
            .collect();
        let header = SnapshotHeader {
            tick: wire_tick(table.tick),
            baseline: base.map_or(KEYFRAME_BASELINE, |b| wire_tick(b.tick)),
            more_parts: false,
            part: 0,
            hash,
            table_crc: table.crc,
            input_ack,
        };
        kappa_proto::parts::encode_snapshot_parts_vec(&s.snapshot(header))
    }
}

/// The truth about an entity at a tick, with the reference it would get.
struct Truth {
    pose: Isometry,
    velocity: Complex,
    reference: Reference,
}

impl Truth {
    fn anchored_at(mut self, tick: u64) -> Self {
        self.reference.anchor = tick;
        self
    }
}

/// Ticks on the wire are u32 (at 60 Hz: 2.2 years of one match).
fn wire_tick(t: u64) -> u32 {
    u32::try_from(t).unwrap_or(u32::MAX - 1)
}
