//! Records ↔ references (SPEC §4.3, §6.3): the snapshot records of a table's references, each
//! absolute or residual against a baseline's reference, whichever is shorter; and the table CRC
//! (SPEC §6.4) over the canonical (all-absolute) records.

use kappa_proto::PoseResidual;
use kappa_proto::error::EncodeError;
use kappa_proto::list::List;
use kappa_proto::snapshot::{
    BodyMotion, BulletRecord, PlayerRecord, RockRecord, ShipMotion, ShipRecord, Snapshot,
    SnapshotHeader,
};

use crate::predict::Predictor;
use crate::table::{RefBody, Reference, Table};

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
        pose: r.pose,
        ux,
        uy,
    }
}

fn abs_motion_body(r: &Reference, speed: u16) -> BodyMotion {
    BodyMotion::Absolute {
        pose: r.pose,
        speed,
    }
}

/// Records of one snapshot, grouped by section.
#[derive(Default)]
pub(crate) struct Sections {
    ships: Vec<ShipRecord>,
    rocks: Vec<RockRecord>,
    bullets: Vec<BulletRecord>,
    pub(crate) removed: Vec<u32>,
    pub(crate) players: Vec<PlayerRecord>,
}

impl Sections {
    /// The record of `r` (id `id`) at table tick `tick`: absolute, or residual against `base`
    /// (the same entity's reference in the baseline) when that is shorter.
    pub(crate) fn push(
        &mut self,
        p: &Predictor,
        id: u32,
        r: &Reference,
        tick: u64,
        base: Option<&Reference>,
    ) {
        let age = p.age(r.anchor, tick);
        let pred = base
            .filter(|b| core::mem::discriminant(&b.body) == core::mem::discriminant(&r.body))
            .map(|b| p.predict_quantized(b, r.anchor));
        let pose_res = pred.map(|q| r.pose.residual_from(q.pose));
        let pose_res_bits = pose_res
            .map(|d| se_bits(d.dqx.into()) + se_bits(d.dqy.into()) + se_bits(d.dh.into()) + 1);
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
                        Some(pose),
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
                            ShipMotion::Residual { pose, dux, duy }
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

    pub(crate) fn snapshot(&self, header: SnapshotHeader) -> Snapshot<'_> {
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
    pose_res: Option<PoseResidual>,
    pose_res_bits: Option<u32>,
    pred: Option<Reference>,
) -> BodyMotion {
    let pspeed = match pred.map(|q| q.body) {
        Some(RefBody::Rock { speed, .. } | RefBody::Bullet { speed, .. }) => Some(speed),
        _ => None,
    };
    match (pose_res, pspeed) {
        (Some(pose), Some(ps)) => {
            let dspeed = i32::from(speed) - i32::from(ps);
            let bits = pose_res_bits.unwrap_or(u32::MAX) + se_bits(dspeed.into());
            if bits < 48 + 14 {
                BodyMotion::Residual { pose, dspeed }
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
