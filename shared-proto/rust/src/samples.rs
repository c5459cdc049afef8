//! Deterministic sample tables for tests, golden vectors, fuzz seeds and size figures: the
//! standard match of SPEC §4.4 (8 ships, 48 rocks, 128 bullets) with plausible values.

use crate::consts::{KEYFRAME_BASELINE, Q};
use crate::list::List;
use crate::motion::{BodyMotion, PoseResidual, QPose, ShipMotion};
use crate::snapshot::{
    BulletRecord, PlayerRecord, RockRecord, RockSize, ShipRecord, Snapshot, SnapshotHeader,
};

/// SplitMix64: a tiny fixed generator, enough for reproducible samples.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `lo..=hi` (hi − lo < 2³²).
    pub fn int(&mut self, lo: i64, hi: i64) -> i64 {
        let span = (hi - lo + 1).unsigned_abs();
        lo + ((self.next_u64() >> 32) % span).cast_signed()
    }
}

/// Records of one reference table plus the player records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleTable {
    /// Section 1.
    pub ships: Vec<ShipRecord>,
    /// Section 2.
    pub rocks: Vec<RockRecord>,
    /// Section 3.
    pub bullets: Vec<BulletRecord>,
    /// Section 4.
    pub removed: Vec<u32>,
    /// Section 5.
    pub players: Vec<PlayerRecord>,
}

impl SampleTable {
    /// The snapshot of these records under `header`.
    #[must_use]
    pub fn snapshot(&self, header: SnapshotHeader) -> Snapshot<'_> {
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

fn pose(rng: &mut Rng) -> QPose {
    let q = i64::from(Q);
    QPose {
        qx: rng.int(-q, q) as i32,
        qy: rng.int(-q, q) as i32,
        h: rng.int(0, 2047) as u16,
        parity: rng.int(0, 1) as u8,
    }
}

/// The keyframe table of a standard match: ships 1..=8 (slots 0..7), rocks 9..=56, bullets
/// 57..=184, all absolute, ages 0..=120, ship speeds up to ±0.5 units/s, rocks 0.1–0.5 units/s,
/// bullets about 1.5 units/s; 8 player records.
#[must_use]
pub fn standard_keyframe() -> SampleTable {
    let mut rng = Rng(0x4B41_5050_4121);
    let mut t = SampleTable::default();
    for i in 0..8u32 {
        let pose = pose(&mut rng);
        t.ships.push(ShipRecord {
            id: 1 + i,
            slot: i as u8,
            flags: rng.int(0, 1) as u8,
            buttons: rng.int(0, 15) as u8,
            age: rng.int(0, 120) as u32,
            motion: ShipMotion::Absolute {
                pose,
                ux: rng.int(-1024, 1024) as i16,
                uy: rng.int(-1024, 1024) as i16,
            },
        });
    }
    for i in 0..48u32 {
        let pose = pose(&mut rng);
        t.rocks.push(RockRecord {
            id: 9 + i,
            size: [RockSize::Small, RockSize::Medium, RockSize::Large][(i % 3) as usize],
            age: rng.int(0, 120) as u32,
            motion: BodyMotion::Absolute {
                pose,
                speed: rng.int(205, 1024) as u16,
            },
        });
    }
    for i in 0..128u32 {
        let pose = pose(&mut rng);
        t.bullets.push(BulletRecord {
            id: 57 + i,
            owner: (i % 8) as u8,
            age: rng.int(0, 120) as u32,
            motion: BodyMotion::Absolute {
                pose,
                speed: rng.int(2900, 3200) as u16,
            },
        });
    }
    t.players = standard_players();
    t
}

/// The 8 player records of the standard match.
#[must_use]
pub fn standard_players() -> Vec<PlayerRecord> {
    (0..8u8)
        .map(|slot| PlayerRecord {
            slot,
            lives: 3,
            alive: slot != 5,
            score: u32::from(slot) * 1250,
        })
        .collect()
}

/// A delta of the standard match with only the 8 ships' references, each residual with
/// residuals in −3..=3 and ages 0..=4, and nothing else.
#[must_use]
pub fn standard_delta_ships() -> SampleTable {
    let mut rng = Rng(0x000D_E17A);
    let ships = (0..8u32)
        .map(|i| ShipRecord {
            id: 1 + i,
            slot: i as u8,
            flags: 0,
            buttons: rng.int(0, 15) as u8,
            age: rng.int(0, 4) as u32,
            motion: ShipMotion::Residual {
                pose: PoseResidual {
                    dqx: rng.int(-3, 3) as i32,
                    dqy: rng.int(-3, 3) as i32,
                    dh: rng.int(-3, 3) as i16,
                    parity: 0,
                },
                dux: rng.int(-3, 3) as i32,
                duy: rng.int(-3, 3) as i32,
            },
        })
        .collect();
    SampleTable {
        ships,
        ..SampleTable::default()
    }
}

/// A keyframe header at `tick` with a hash (the first snapshot of a second).
#[must_use]
pub const fn keyframe_header(tick: u32, table_crc: u32) -> SnapshotHeader {
    SnapshotHeader {
        tick,
        baseline: KEYFRAME_BASELINE,
        more_parts: false,
        part: 0,
        hash: Some(0x0123_4567_89AB_CDEF),
        table_crc,
        input_ack: tick - 2,
    }
}

/// A delta header at `tick` against `baseline`, without a hash.
#[must_use]
pub const fn delta_header(tick: u32, baseline: u32, table_crc: u32) -> SnapshotHeader {
    SnapshotHeader {
        tick,
        baseline,
        more_parts: false,
        part: 0,
        hash: None,
        table_crc,
        input_ack: tick - 1,
    }
}
