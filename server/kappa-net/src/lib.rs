//! # kappa-net: references, prediction and snapshot deltas
//!
//! The layer between `kappa-sim`'s float state and `kappa-proto`'s integer messages
//! (`shared-proto/SPEC.md` §4.2, §6). The server publishes, for every entity, a **reference** — a
//! quantized state at an anchor tick — and every receiver predicts the entity's motion from it:
//! rocks and bullets by the exact geodesic flow, ships by the game's own ship integrator with the
//! reference's buttons held. A reference is re-issued only when the truth leaves its prediction,
//! so an entity that moves as predicted costs nothing on the wire, whatever its speed.
//!
//! ## Layout
//! - [`Reference`], [`Table`]: the quantized state of one entity, of a whole match at a snapshot
//!   tick (with its CRC, SPEC §6.4).
//! - [`Predictor`]: dequantization and prediction (SPEC §6.3); the TypeScript client mirrors it.
//! - [`Publisher`] (server): keeps the table up to date from a `World`, its recent history, and
//!   encodes keyframes and deltas against any baseline in it.
//! - [`Assembler`] (receivers: bots, tests): applies snapshot parts to a baseline table, checks
//!   the CRC.

use std::collections::{BTreeMap, VecDeque};
use std::fmt;
use std::sync::Arc;

use kappa_geom::{Complex, Isometry, Surface, SurfaceKind, Twist};
use kappa_proto::consts::{KEYFRAME_BASELINE, MAX_REF_AGE_SNAPSHOTS, REF_TOLERANCE};
use kappa_proto::error::EncodeError;
use kappa_proto::list::List;
use kappa_proto::quant;
use kappa_proto::snapshot::{
    BodyMotion, BulletRecord, PlayerRecord, RockRecord, RockSize, ShipMotion, ShipRecord, Snapshot,
    SnapshotHeader,
};
use kappa_sim::config::{SHIP_MAX_SPEED, SHIP_THRUST, SHIP_TURN_RATE, TICK};
use kappa_sim::integrate::{TurnStep, ship_step};
use kappa_sim::{Buttons, EntityKind, World};

/// A new reference is issued when the predicted heading is off by more than this, rad (≈ 2.7
/// quantization steps of 2π/2048).
pub const HEADING_TOLERANCE: f64 = 8e-3;
/// A new ship reference is issued when the predicted body velocity is off by more than this,
/// metric units/s.
pub const VELOCITY_TOLERANCE: f64 = 2e-3;
/// [`REF_TOLERANCE`] plus the slack of one quantization step, for tests that compare predictions
/// with the truth.
pub const REF_TOLERANCE_FOR_TESTS: f64 = REF_TOLERANCE + 1e-4;
/// Snapshot tables kept for deltas by [`Publisher`] (4 s at 30 Hz); an older baseline gets a
/// keyframe.
pub const HISTORY: usize = 120;

/// A quantized pose (SPEC §6.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct QPose {
    /// Chart x · Q/ρ.
    pub qx: i32,
    /// Chart y · Q/ρ.
    pub qy: i32,
    /// Heading · 2048/2π.
    pub h: u16,
    /// ε.
    pub parity: u8,
}

/// What kind of entity a reference describes, with its kind's fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RefBody {
    /// A ship (SPEC §4.3 section 1).
    Ship {
        /// Owner's slot.
        slot: u8,
        /// Bit 0 invulnerable.
        flags: u8,
        /// Buttons held from the anchor on.
        buttons: u8,
        /// Body velocity / `VEL_STEP`.
        ux: i16,
        /// Body velocity / `VEL_STEP`.
        uy: i16,
    },
    /// A rock (section 2).
    Rock {
        /// Size class.
        size: RockSize,
        /// Speed / `VEL_STEP`.
        speed: u16,
    },
    /// A bullet (section 3).
    Bullet {
        /// Shooter's slot.
        owner: u8,
        /// Speed / `VEL_STEP`.
        speed: u16,
    },
}

/// The quantized state of one entity at its anchor tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Reference {
    /// The tick the state is for (a snapshot tick).
    pub anchor: u64,
    /// Pose.
    pub pose: QPose,
    /// Kind and kind-specific fields.
    pub body: RefBody,
}

/// The reference table of a match at a snapshot tick (SPEC §4.2).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Table {
    /// The snapshot tick T.
    pub tick: u64,
    /// References by entity id.
    pub entities: BTreeMap<u32, Reference>,
    /// Player records by slot.
    pub players: BTreeMap<u8, PlayerRecord>,
    /// CRC of the canonical encoding (SPEC §6.4).
    pub crc: u32,
}

/// A predicted float state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Predicted {
    /// Pose, reduced into the domain.
    pub pose: Isometry,
    /// Body velocity (ships: `u`; rocks and bullets: `(speed, 0)`).
    pub velocity: Complex,
}

/// Why a snapshot could not be applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ApplyError {
    /// A delta against a baseline this receiver does not hold.
    MissingBaseline(u32),
    /// A residual record for an entity absent from the baseline, or of another kind.
    ResidualWithoutBase(u32),
    /// A part out of order (another tick, or a part number that does not follow).
    PartOutOfOrder,
    /// The assembled table's CRC differs from the header's: ask for a keyframe.
    CrcMismatch,
    /// An age that puts the anchor before tick 0 or after T.
    BadAge(u32),
}

impl fmt::Display for ApplyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::MissingBaseline(b) => write!(f, "delta against baseline {b}, which is not held"),
            Self::ResidualWithoutBase(id) => {
                write!(f, "residual record for entity {id} with no base")
            }
            Self::PartOutOfOrder => f.write_str("snapshot part out of order"),
            Self::CrcMismatch => f.write_str("table CRC mismatch"),
            Self::BadAge(id) => write!(f, "entity {id}: age out of range"),
        }
    }
}

impl std::error::Error for ApplyError {}

/// Dequantization and prediction for one match (SPEC §6.3).
#[derive(Clone, Debug)]
pub struct Predictor {
    surface: &'static Surface,
    rho: f64,
    /// Ticks per snapshot interval.
    interval: u64,
    turns: [TurnStep; 3],
}

impl Predictor {
    /// For a match on `surface` sending a snapshot every `interval` ticks.
    ///
    /// # Panics
    /// If `interval` is 0.
    #[must_use]
    pub fn new(surface: SurfaceKind, interval: u64) -> Self {
        assert!(interval > 0, "snapshot interval must be at least one tick");
        let turn = |s: f64| TurnStep::new(s * SHIP_TURN_RATE, TICK);
        Self {
            surface: surface.surface(),
            rho: quant::rho(surface),
            interval,
            turns: [turn(-1.0), turn(0.0), turn(1.0)],
        }
    }

    /// The surface.
    #[must_use]
    pub fn surface(&self) -> &'static Surface {
        self.surface
    }

    /// Ticks per snapshot interval.
    #[must_use]
    pub fn interval(&self) -> u64 {
        self.interval
    }

    /// The isometry of a quantized pose (renormalised, reduced).
    #[must_use]
    pub fn pose(&self, q: QPose) -> Isometry {
        quant::pose_isometry(self.surface, q.qx, q.qy, q.h, q.parity)
    }

    /// Quantize a pose (in the domain).
    #[must_use]
    pub fn quantize(&self, pose: Isometry) -> QPose {
        let (qx, qy, h, parity) =
            quant::quantize_pose(pose.position(), pose.heading(), pose.parity, self.rho);
        QPose { qx, qy, h, parity }
    }

    fn reduce(&self, pose: Isometry) -> Isometry {
        self.surface.try_reduce_pose(pose).map_or(pose, |r| r.value)
    }

    /// The state predicted from `r` at `tick` (≥ the anchor; ships step whole ticks).
    #[must_use]
    pub fn predict(&self, r: &Reference, tick: u64) -> Predicted {
        let start = self.pose(r.pose);
        match r.body {
            RefBody::Ship { ux, uy, .. } => {
                let at_anchor = Predicted {
                    pose: start,
                    velocity: quant::dequantize_ship_velocity(ux, uy),
                };
                self.advance_ship(r, at_anchor, tick.saturating_sub(r.anchor))
            }
            RefBody::Rock { speed, .. } | RefBody::Bullet { speed, .. } => {
                // Ticks as f64: exact for any tick count a match reaches.
                let n = tick.saturating_sub(r.anchor);
                self.predict_body(start, quant::dequantize_speed(speed), n as f64)
            }
        }
    }

    /// `n` more ticks of a ship predicted from `r` (its buttons held) from the state `from`.
    /// Stepping a cached state on gives exactly the bits of predicting from the anchor: the
    /// same operations in the same order.
    #[must_use]
    pub fn advance_ship(&self, r: &Reference, from: Predicted, n: u64) -> Predicted {
        let k = self.surface.kappa;
        let buttons = match r.body {
            RefBody::Ship { buttons, .. } => Buttons::from_bits_truncate(buttons),
            _ => Buttons::NONE,
        };
        let turn = self.turns[usize::from((buttons.turn() + 1).unsigned_abs())];
        let thrust = if buttons.contains(Buttons::THRUST) {
            SHIP_THRUST
        } else {
            0.0
        };
        let mut pose = from.pose;
        let mut u = from.velocity;
        for _ in 0..n {
            let (p, v) = ship_step(k, pose, u, turn, thrust, SHIP_MAX_SPEED, TICK);
            pose = self.reduce(p);
            u = v;
        }
        Predicted { pose, velocity: u }
    }

    /// A rock or bullet at `pose` moving at `speed` along its heading, `ticks` later (any real
    /// number of ticks: the client draws between them).
    #[must_use]
    pub fn predict_body(&self, pose: Isometry, speed: f64, ticks: f64) -> Predicted {
        let k = self.surface.kappa;
        let step = Twist::new(0.0, Complex::real(speed)).exp(k, ticks * TICK);
        Predicted {
            pose: self.reduce(pose.compose(k, step)),
            velocity: Complex::real(speed),
        }
    }

    /// The quantized prediction of `r` at `tick` (the base of a residual record).
    #[must_use]
    pub fn predict_quantized(&self, r: &Reference, tick: u64) -> Reference {
        let p = self.predict(r, tick);
        let body = match r.body {
            RefBody::Ship {
                slot,
                flags,
                buttons,
                ..
            } => {
                let (ux, uy) = quant::quantize_ship_velocity(p.velocity);
                RefBody::Ship {
                    slot,
                    flags,
                    buttons,
                    ux,
                    uy,
                }
            }
            other => other,
        };
        Reference {
            anchor: tick,
            pose: self.quantize(p.pose),
            body,
        }
    }

    /// Snapshot intervals from `anchor` to `tick`.
    fn age(&self, anchor: u64, tick: u64) -> u32 {
        u32::try_from((tick.saturating_sub(anchor)) / self.interval).unwrap_or(u32::MAX)
    }
}

// ---------------------------------------------------------------------------------------------
// Records ↔ references

fn se_bits(v: i64) -> u32 {
    let z = if v >= 0 { 2 * v } else { -2 * v - 1 }.unsigned_abs();
    2 * (z + 1).ilog2() + 1
}

fn abs_motion_ship(r: &Reference) -> ShipMotion {
    let (ux, uy) = match r.body {
        RefBody::Ship { ux, uy, .. } => (ux, uy),
        _ => (0, 0),
    };
    ShipMotion::Absolute {
        qx: r.pose.qx,
        qy: r.pose.qy,
        h: r.pose.h,
        parity: r.pose.parity,
        ux,
        uy,
    }
}

fn abs_motion_body(r: &Reference, speed: u16) -> BodyMotion {
    BodyMotion::Absolute {
        qx: r.pose.qx,
        qy: r.pose.qy,
        h: r.pose.h,
        parity: r.pose.parity,
        speed,
    }
}

/// Records of one snapshot, grouped by section.
#[derive(Default)]
struct Sections {
    ships: Vec<ShipRecord>,
    rocks: Vec<RockRecord>,
    bullets: Vec<BulletRecord>,
    removed: Vec<u32>,
    players: Vec<PlayerRecord>,
}

impl Sections {
    /// The record of `r` (id `id`) at table tick `tick`: absolute, or residual against `base`
    /// (the same entity's reference in the baseline) when that is shorter.
    fn push(&mut self, p: &Predictor, id: u32, r: &Reference, tick: u64, base: Option<&Reference>) {
        let age = p.age(r.anchor, tick);
        let pred = base
            .filter(|b| core::mem::discriminant(&b.body) == core::mem::discriminant(&r.body))
            .map(|b| p.predict_quantized(b, r.anchor));
        let pose_res = pred.map(|q| {
            (
                r.pose.qx - q.pose.qx,
                r.pose.qy - q.pose.qy,
                quant::heading_residual(r.pose.h, q.pose.h),
            )
        });
        let pose_res_bits = pose_res
            .map(|(dx, dy, dh)| se_bits(dx.into()) + se_bits(dy.into()) + se_bits(dh.into()) + 1);
        match r.body {
            RefBody::Ship {
                slot,
                flags,
                buttons,
                ux,
                uy,
            } => {
                let motion = match (pose_res, pred.map(|q| q.body)) {
                    (
                        Some((dqx, dqy, dh)),
                        Some(RefBody::Ship {
                            ux: pux, uy: puy, ..
                        }),
                    ) => {
                        let dux = i32::from(ux) - i32::from(pux);
                        let duy = i32::from(uy) - i32::from(puy);
                        let bits = pose_res_bits.unwrap_or(u32::MAX)
                            + se_bits(dux.into())
                            + se_bits(duy.into());
                        if bits < 48 + 32 {
                            ShipMotion::Residual {
                                dqx,
                                dqy,
                                dh,
                                parity: r.pose.parity,
                                dux,
                                duy,
                            }
                        } else {
                            abs_motion_ship(r)
                        }
                    }
                    _ => abs_motion_ship(r),
                };
                self.ships.push(ShipRecord {
                    id,
                    slot,
                    flags,
                    buttons,
                    age,
                    motion,
                });
            }
            RefBody::Rock { size, speed } => {
                let motion = body_motion(r, speed, pose_res, pose_res_bits, pred);
                self.rocks.push(RockRecord {
                    id,
                    size,
                    age,
                    motion,
                });
            }
            RefBody::Bullet { owner, speed } => {
                let motion = body_motion(r, speed, pose_res, pose_res_bits, pred);
                self.bullets.push(BulletRecord {
                    id,
                    owner,
                    age,
                    motion,
                });
            }
        }
    }

    fn snapshot(&self, header: SnapshotHeader) -> Snapshot<'_> {
        Snapshot {
            header,
            ships: List::from_slice(&self.ships),
            rocks: List::from_slice(&self.rocks),
            bullets: List::from_slice(&self.bullets),
            removed: List::from_slice(&self.removed),
            players: List::from_slice(&self.players),
        }
    }
}

fn body_motion(
    r: &Reference,
    speed: u16,
    pose_res: Option<(i32, i32, i16)>,
    pose_res_bits: Option<u32>,
    pred: Option<Reference>,
) -> BodyMotion {
    let pspeed = match pred.map(|q| q.body) {
        Some(RefBody::Rock { speed, .. } | RefBody::Bullet { speed, .. }) => Some(speed),
        _ => None,
    };
    match (pose_res, pspeed) {
        (Some((dqx, dqy, dh)), Some(ps)) => {
            let dspeed = i32::from(speed) - i32::from(ps);
            let bits = pose_res_bits.unwrap_or(u32::MAX) + se_bits(dspeed.into());
            if bits < 48 + 14 {
                BodyMotion::Residual {
                    dqx,
                    dqy,
                    dh,
                    parity: r.pose.parity,
                    dspeed,
                }
            } else {
                abs_motion_body(r, speed)
            }
        }
        _ => abs_motion_body(r, speed),
    }
}

/// The CRC of a table's canonical encoding (SPEC §6.4).
///
/// # Errors
/// If a reference holds a value the protocol cannot carry (a bug of the publisher).
pub fn table_crc(p: &Predictor, table: &Table) -> Result<u32, EncodeError> {
    let mut s = Sections::default();
    for (&id, r) in &table.entities {
        s.push(p, id, r, table.tick, None);
    }
    let mut scratch = Vec::new();
    kappa_proto::crc::table_crc(
        List::from_slice(&s.ships),
        List::from_slice(&s.rocks),
        List::from_slice(&s.bullets),
        &mut scratch,
    )
}

// ---------------------------------------------------------------------------------------------
// Publisher (server side)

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
    /// the buttons each player's ship holds from this tick on.
    pub fn publish(&mut self, tick: u64, world: &World, buttons: &[Buttons; 16]) -> Arc<Table> {
        let p = &self.predictor;
        let max_age = u64::from(MAX_REF_AGE_SNAPSHOTS) * p.interval;
        let mut next = BTreeMap::new();
        let mut predictions = BTreeMap::new();
        let mut reissued = 0;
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
        let k = p.surface.kappa;
        match e.kind {
            EntityKind::Ship => {
                let slot = e.owner.map_or(0, |o| o.get());
                let b = buttons
                    .get(usize::from(slot))
                    .copied()
                    .unwrap_or(Buttons::NONE);
                let (ux, uy) = quant::quantize_ship_velocity(e.velocity.v);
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
                let qs = quant::quantize_speed(speed);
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
            .surface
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

// ---------------------------------------------------------------------------------------------
// Assembler (receiver side)

/// Applies snapshots (and their parts) to held tables (receiver side: bots, tests).
#[derive(Debug)]
pub struct Assembler {
    predictor: Predictor,
    held: VecDeque<Arc<Table>>,
    pending: Option<(SnapshotHeader, Table, u8)>,
}

impl Assembler {
    /// For a match on `surface` with a snapshot every `interval` ticks.
    #[must_use]
    pub fn new(surface: SurfaceKind, interval: u64) -> Self {
        Self {
            predictor: Predictor::new(surface, interval),
            held: VecDeque::with_capacity(HISTORY),
            pending: None,
        }
    }

    /// The predictor.
    #[must_use]
    pub fn predictor(&self) -> &Predictor {
        &self.predictor
    }

    /// The newest complete table.
    #[must_use]
    pub fn latest(&self) -> Option<&Arc<Table>> {
        self.held.back()
    }

    /// Apply one snapshot part. Returns the new table when its last part has arrived.
    ///
    /// # Errors
    /// [`ApplyError`]; after a [`ApplyError::CrcMismatch`] or [`ApplyError::MissingBaseline`] the
    /// receiver should ask for a keyframe (`Ack 0`).
    pub fn push(&mut self, snap: &Snapshot<'_>) -> Result<Option<Arc<Table>>, ApplyError> {
        let h = snap.header;
        let tick = u64::from(h.tick);
        let (mut table, expected_part) = match self.pending.take() {
            Some((ph, t, next)) if ph.tick == h.tick && h.part == next => (t, next),
            Some(_) if h.part != 0 => return Err(ApplyError::PartOutOfOrder),
            None if h.part != 0 => return Err(ApplyError::PartOutOfOrder),
            _ => {
                let start = if h.is_keyframe() {
                    Table::default()
                } else {
                    let b = u64::from(h.baseline);
                    let i = self.held.partition_point(|t| t.tick < b);
                    match self.held.get(i).filter(|t| t.tick == b) {
                        Some(t) => Table::clone(t),
                        None => return Err(ApplyError::MissingBaseline(h.baseline)),
                    }
                };
                (start, 0)
            }
        };
        let base = table.clone();
        let p = &self.predictor;
        let interval = p.interval;
        let anchor = |age: u32, id: u32| -> Result<u64, ApplyError> {
            tick.checked_sub(u64::from(age) * interval)
                .ok_or(ApplyError::BadAge(id))
        };
        for r in snap.ships.iter() {
            let a = anchor(r.age, r.id)?;
            let (pose, ux, uy) = match r.motion {
                ShipMotion::Absolute {
                    qx,
                    qy,
                    h,
                    parity,
                    ux,
                    uy,
                } => (QPose { qx, qy, h, parity }, ux, uy),
                ShipMotion::Residual {
                    dqx,
                    dqy,
                    dh,
                    parity,
                    dux,
                    duy,
                } => {
                    let b = base
                        .entities
                        .get(&r.id)
                        .filter(|b| matches!(b.body, RefBody::Ship { .. }))
                        .ok_or(ApplyError::ResidualWithoutBase(r.id))?;
                    let q = p.predict_quantized(b, a);
                    let RefBody::Ship {
                        ux: pux, uy: puy, ..
                    } = q.body
                    else {
                        return Err(ApplyError::ResidualWithoutBase(r.id));
                    };
                    (
                        apply_pose_residual(q.pose, dqx, dqy, dh, parity),
                        clamp_i16(i32::from(pux) + dux),
                        clamp_i16(i32::from(puy) + duy),
                    )
                }
            };
            table.entities.insert(
                r.id,
                Reference {
                    anchor: a,
                    pose,
                    body: RefBody::Ship {
                        slot: r.slot,
                        flags: r.flags,
                        buttons: r.buttons,
                        ux,
                        uy,
                    },
                },
            );
        }
        for r in snap.rocks.iter() {
            let a = anchor(r.age, r.id)?;
            let (pose, speed) = body_from(p, &base, r.id, a, r.motion, true)?;
            table.entities.insert(
                r.id,
                Reference {
                    anchor: a,
                    pose,
                    body: RefBody::Rock {
                        size: r.size,
                        speed,
                    },
                },
            );
        }
        for r in snap.bullets.iter() {
            let a = anchor(r.age, r.id)?;
            let (pose, speed) = body_from(p, &base, r.id, a, r.motion, false)?;
            table.entities.insert(
                r.id,
                Reference {
                    anchor: a,
                    pose,
                    body: RefBody::Bullet {
                        owner: r.owner,
                        speed,
                    },
                },
            );
        }
        for id in snap.removed.iter() {
            table.entities.remove(&id);
        }
        for pr in snap.players.iter() {
            table.players.insert(pr.slot, pr);
        }
        if h.more_parts {
            self.pending = Some((h, table, expected_part + 1));
            return Ok(None);
        }
        table.tick = tick;
        let crc = table_crc(p, &table).map_err(|_| ApplyError::CrcMismatch)?;
        if crc != h.table_crc {
            return Err(ApplyError::CrcMismatch);
        }
        table.crc = crc;
        let table = Arc::new(table);
        // Keep ascending order; a late older snapshot is simply not kept.
        if self.held.back().is_none_or(|t| t.tick < tick) {
            if self.held.len() == HISTORY {
                self.held.pop_front();
            }
            self.held.push_back(table.clone());
        }
        Ok(Some(table))
    }
}

fn clamp_i16(v: i32) -> i16 {
    i16::try_from(v).unwrap_or(if v < 0 { i16::MIN } else { i16::MAX })
}

fn apply_pose_residual(base: QPose, dqx: i32, dqy: i32, dh: i16, parity: u8) -> QPose {
    let q = kappa_proto::consts::Q;
    QPose {
        qx: (base.qx + dqx).clamp(-q, q),
        qy: (base.qy + dqy).clamp(-q, q),
        h: quant::apply_heading_residual(base.h, dh),
        parity,
    }
}

fn body_from(
    p: &Predictor,
    base: &Table,
    id: u32,
    anchor: u64,
    motion: BodyMotion,
    rock: bool,
) -> Result<(QPose, u16), ApplyError> {
    match motion {
        BodyMotion::Absolute {
            qx,
            qy,
            h,
            parity,
            speed,
        } => Ok((QPose { qx, qy, h, parity }, speed)),
        BodyMotion::Residual {
            dqx,
            dqy,
            dh,
            parity,
            dspeed,
        } => {
            let b = base
                .entities
                .get(&id)
                .filter(|b| match b.body {
                    RefBody::Rock { .. } => rock,
                    RefBody::Bullet { .. } => !rock,
                    RefBody::Ship { .. } => false,
                })
                .ok_or(ApplyError::ResidualWithoutBase(id))?;
            let q = p.predict_quantized(b, anchor);
            let ps = match q.body {
                RefBody::Rock { speed, .. } | RefBody::Bullet { speed, .. } => speed,
                RefBody::Ship { .. } => 0,
            };
            let speed = u16::try_from((i32::from(ps) + dspeed).clamp(0, 16_383)).unwrap_or(0);
            Ok((apply_pose_residual(q.pose, dqx, dqy, dh, parity), speed))
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Match constants for the Welcome

/// The simulation constants a client needs, in wire order (SPEC §4.1 `constants`): ship radius,
/// rock radii (small, medium, large), bullet radius, ship turn rate (rad/s), ship thrust
/// (units/s²), ship speed cap (units/s), muzzle speed (units/s), bullet range (units), tick (s).
/// The client's ship predictor uses exactly these values.
#[must_use]
pub fn wire_constants() -> Vec<f64> {
    use kappa_sim::config::{BULLET_RADIUS, BULLET_RANGE, BULLET_SPEED, ROCK_RADIUS, SHIP_RADIUS};
    vec![
        SHIP_RADIUS,
        ROCK_RADIUS[2],
        ROCK_RADIUS[1],
        ROCK_RADIUS[0],
        BULLET_RADIUS,
        SHIP_TURN_RATE,
        SHIP_THRUST,
        SHIP_MAX_SPEED,
        BULLET_SPEED,
        BULLET_RANGE,
        TICK,
    ]
}

/// Outlines in body coordinates (x forward, y to the left) as fractions ×127 of the body's
/// radius, in wire order: ship, rock small, rock medium, rock large, bullet (SPEC §4.1).
#[must_use]
pub fn shapes() -> Vec<Vec<[i8; 2]>> {
    // The classic Asteroids ship: a nose, two wing tips and a notch at the back.
    let ship = vec![[127, 0], [-90, 80], [-50, 0], [-90, -80]];
    // Rocks: lumpy polygons, one per size, fixed so every client draws the same rock.
    let rock = |bumps: &[i8]| -> Vec<[i8; 2]> {
        let n = bumps.len();
        bumps
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                let a = core::f64::consts::TAU * i as f64 / n as f64;
                let r = f64::from(r);
                // |r| ≤ 127 and |cos|, |sin| ≤ 1: the products fit an i8.
                [
                    (r * libm_cos(a)).round() as i8,
                    (r * libm_sin(a)).round() as i8,
                ]
            })
            .collect()
    };
    let small = rock(&[127, 100, 120, 95, 127, 105, 118]);
    let medium = rock(&[127, 96, 118, 127, 92, 120, 104, 127, 98]);
    let large = rock(&[120, 127, 94, 116, 127, 100, 121, 90, 127, 110, 99]);
    let bullet = vec![[127, 0], [0, 127], [-127, 0], [0, -127]];
    vec![ship, small, medium, large, bullet]
}

fn libm_cos(x: f64) -> f64 {
    Complex::cis(x).re
}

fn libm_sin(x: f64) -> f64 {
    Complex::cis(x).im
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stepping a cached ship prediction on gives the same bits as predicting from the anchor.
    #[test]
    fn advancing_a_cached_prediction_is_exact() {
        for kind in SurfaceKind::ALL {
            let p = Predictor::new(kind, 2);
            for buttons in 0..16u8 {
                let r = Reference {
                    anchor: 100,
                    pose: QPose {
                        qx: 40_000,
                        qy: -70_000,
                        h: 1234,
                        parity: buttons & 1,
                    },
                    body: RefBody::Ship {
                        slot: 0,
                        flags: 0,
                        buttons,
                        ux: 900,
                        uy: -300,
                    },
                };
                let mut cached = p.predict(&r, 100);
                for t in (102..=340).step_by(2) {
                    cached = p.advance_ship(&r, cached, 2);
                    assert_eq!(
                        cached,
                        p.predict(&r, t),
                        "{kind} buttons {buttons} tick {t}"
                    );
                }
            }
        }
    }
}
