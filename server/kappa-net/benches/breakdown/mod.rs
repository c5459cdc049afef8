//! Where a delta's bits go: the bandwidth bench decodes every delta it encodes and charges each
//! field's bits (SPEC §4.3, §7) to a row — section (ships, rocks, bullets), mode (absolute or
//! residual) and origin (an entity new since the baseline, or one whose reference was re-issued)
//! — and the rest to the header, the section counts, the removed ids, the player records and the
//! padding. [`Breakdown::print`] prints the table per delta, with kbit/s at the snapshot rate.

use std::collections::BTreeMap;

use kappa_net::Table;
use kappa_proto::bits::ue_len;
use kappa_proto::consts::{
    BUTTONS_BITS, HEADING_BITS, OWNER_BITS, POSITION_BITS, SHIP_FLAGS_BITS, SHIP_VELOCITY_BITS,
    SIZE_BITS, SLOT_BITS, SPEED_BITS,
};
use kappa_proto::{BodyMotion, PoseResidual, QPose, ServerMsg, ShipMotion};

fn se_len(v: i64) -> u64 {
    u64::from(kappa_proto::bits::se_len(v))
}

fn pose_bits(_: QPose) -> u64 {
    u64::from(2 * POSITION_BITS + HEADING_BITS + 1)
}

fn residual_bits(r: PoseResidual) -> u64 {
    se_len(r.dqx.into()) + se_len(r.dqy.into()) + se_len(r.dh.into()) + 1
}

/// A row's key: section, residual mode, new since the baseline.
type Key = (&'static str, bool, bool);

#[derive(Default, Clone, Copy)]
struct Row {
    items: u64,
    id: u64,
    kind: u64,
    age: u64,
    pose: u64,
    velocity: u64,
}

impl Row {
    fn total(&self) -> u64 {
        self.id + self.kind + self.age + self.pose + self.velocity
    }
}

/// Bits of the deltas added so far, by row and field.
#[derive(Default)]
pub(crate) struct Breakdown {
    rows: BTreeMap<Key, Row>,
    deltas: u64,
    header: u64,
    counts: u64,
    removed: (u64, u64),
    players: (u64, u64),
    padding: u64,
    total: u64,
}

impl Breakdown {
    /// Charge the parts of one delta against `base` (the baseline table the encoder used).
    pub(crate) fn add(&mut self, parts: &[Vec<u8>], base: &Table) {
        self.deltas += 1;
        for bytes in parts {
            let Ok(ServerMsg::Snapshot(s)) = ServerMsg::decode(bytes) else {
                panic!("the publisher's parts decode");
            };
            let header_bits = 8 * s.header.encoded_len() as u64;
            self.header += header_bits;
            self.total += 8 * bytes.len() as u64;
            let mut used = header_bits;
            for n in [
                s.ships.len(),
                s.rocks.len(),
                s.bullets.len(),
                s.removed.len(),
                s.players.len(),
            ] {
                let b = u64::from(ue_len(n as u64));
                self.counts += b;
                used += b;
            }
            let mut prev = -1i64;
            let gap = |id: u32, prev: &mut i64| {
                let g = u64::from(ue_len((i64::from(id) - *prev - 1) as u64));
                *prev = i64::from(id);
                g
            };
            for r in s.ships.iter() {
                let (residual, pose, velocity) = match r.motion {
                    ShipMotion::Absolute { pose, .. } => {
                        (false, pose_bits(pose), 2 * u64::from(SHIP_VELOCITY_BITS))
                    }
                    ShipMotion::Residual { pose, dux, duy } => (
                        true,
                        residual_bits(pose),
                        se_len(dux.into()) + se_len(duy.into()),
                    ),
                };
                let row = Row {
                    items: 1,
                    id: gap(r.id, &mut prev),
                    kind: 1 + u64::from(SLOT_BITS + SHIP_FLAGS_BITS + BUTTONS_BITS),
                    age: u64::from(ue_len(r.age.into())),
                    pose,
                    velocity,
                };
                used += self.charge(("ships", residual, !base.entities.contains_key(&r.id)), row);
            }
            prev = -1;
            for r in s.rocks.iter() {
                let row = body_row(gap(r.id, &mut prev), SIZE_BITS, r.age, r.motion);
                let key = (
                    "rocks",
                    r.motion.is_residual(),
                    !base.entities.contains_key(&r.id),
                );
                used += self.charge(key, row);
            }
            prev = -1;
            for r in s.bullets.iter() {
                let row = body_row(gap(r.id, &mut prev), OWNER_BITS, r.age, r.motion);
                let key = (
                    "bullets",
                    r.motion.is_residual(),
                    !base.entities.contains_key(&r.id),
                );
                used += self.charge(key, row);
            }
            prev = -1;
            for id in s.removed.iter() {
                let b = gap(id, &mut prev);
                self.removed.0 += 1;
                self.removed.1 += b;
                used += b;
            }
            for p in s.players.iter() {
                let b = u64::from(SLOT_BITS) + 3 + 1 + u64::from(ue_len(p.score.into()));
                self.players.0 += 1;
                self.players.1 += b;
                used += b;
            }
            self.padding += 8 * bytes.len() as u64 - used;
        }
    }

    fn charge(&mut self, key: Key, row: Row) -> u64 {
        let r = self.rows.entry(key).or_default();
        r.items += row.items;
        r.id += row.id;
        r.kind += row.kind;
        r.age += row.age;
        r.pose += row.pose;
        r.velocity += row.velocity;
        row.total()
    }

    /// Print the table: items and bits per delta, by row and field; kbit/s at `per_second`
    /// snapshots a second.
    pub(crate) fn print(&self, title: &str, per_second: f64) {
        let d = self.deltas.max(1) as f64;
        let kbit = |bits: u64| bits as f64 / d * per_second / 1000.0;
        println!(
            "  {title}: {:.0} bits per delta = {:.1} kbit/s",
            self.total as f64 / d,
            kbit(self.total)
        );
        println!(
            "    {:<8} {:<5} {:<8} {:>7} {:>7} {:>6} {:>6} {:>6} {:>7} {:>6} {:>8} {:>7} {:>5}",
            "section",
            "mode",
            "origin",
            "items/Δ",
            "bits/Δ",
            "id",
            "kind",
            "age",
            "pose",
            "vel",
            "bits/item",
            "kbit/s",
            "share"
        );
        for (&(section, residual, new), r) in &self.rows {
            let t = r.total();
            println!(
                "    {:<8} {:<5} {:<8} {:>7.2} {:>7.1} {:>6.1} {:>6.1} {:>6.1} {:>7.1} {:>6.1} {:>8.1} {:>7.2} {:>4.0}%",
                section,
                if residual { "resid" } else { "abs" },
                if new { "new" } else { "reissue" },
                r.items as f64 / d,
                t as f64 / d,
                r.id as f64 / d,
                r.kind as f64 / d,
                r.age as f64 / d,
                r.pose as f64 / d,
                r.velocity as f64 / d,
                t as f64 / r.items.max(1) as f64,
                kbit(t),
                100.0 * t as f64 / self.total.max(1) as f64,
            );
        }
        for (name, items, bits) in [
            ("removed", self.removed.0, self.removed.1),
            ("players", self.players.0, self.players.1),
            ("header", 0, self.header),
            ("counts", 0, self.counts),
            ("padding", 0, self.padding),
        ] {
            println!(
                "    {:<23} {:>7.2} {:>7.1} {:>60.2} {:>4.0}%",
                name,
                items as f64 / d,
                bits as f64 / d,
                kbit(bits),
                100.0 * bits as f64 / self.total.max(1) as f64,
            );
        }
    }
}

fn body_row(id: u64, kind_bits: u32, age: u32, motion: BodyMotion) -> Row {
    let (pose, velocity) = match motion {
        BodyMotion::Absolute { pose, .. } => (pose_bits(pose), u64::from(SPEED_BITS)),
        BodyMotion::Residual { pose, dspeed } => (residual_bits(pose), se_len(dspeed.into())),
    };
    Row {
        items: 1,
        id,
        kind: 1 + u64::from(kind_bits),
        age: u64::from(ue_len(age.into())),
        pose,
        velocity,
    }
}
