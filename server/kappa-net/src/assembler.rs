//! The receiver side (bots, tests; SPEC §4.4, §6.3–6.4): an [`Assembler`] applies snapshot parts
//! to the held baseline table, decodes residual records against the baseline's predictions and
//! checks the assembled table's CRC. The TypeScript mirror is the `Assembler` of
//! `client/src/net/table.ts`.

use std::collections::VecDeque;
use std::fmt;
use std::sync::Arc;

use kappa_geom::SurfaceKind;
use kappa_proto::motion::apply_speed_residual;
use kappa_proto::snapshot::{BodyMotion, ShipMotion, Snapshot, SnapshotHeader};

use crate::predict::Predictor;
use crate::records::table_crc;
use crate::table::{HISTORY, QPose, RefBody, Reference, Table};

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
        let interval = p.interval();
        let anchor = |age: u32, id: u32| -> Result<u64, ApplyError> {
            tick.checked_sub(u64::from(age) * interval)
                .ok_or(ApplyError::BadAge(id))
        };
        for r in snap.ships.iter() {
            let a = anchor(r.age, r.id)?;
            let (pose, ux, uy) = match r.motion {
                ShipMotion::Absolute { pose, ux, uy } => (pose, ux, uy),
                ShipMotion::Residual { pose, dux, duy } => {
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
                        q.pose.with_residual(pose),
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

fn body_from(
    p: &Predictor,
    base: &Table,
    id: u32,
    anchor: u64,
    motion: BodyMotion,
    rock: bool,
) -> Result<(QPose, u16), ApplyError> {
    match motion {
        BodyMotion::Absolute { pose, speed } => Ok((pose, speed)),
        BodyMotion::Residual { pose, dspeed } => {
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
            Ok((q.pose.with_residual(pose), apply_speed_residual(ps, dspeed)))
        }
    }
}
