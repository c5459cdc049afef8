//! References and reference tables (SPEC §4.2, §6.4): the quantized state of one entity
//! ([`Reference`], with its kind's fields in [`RefBody`]) and of a whole match at a snapshot tick
//! ([`Table`], with its CRC). The TypeScript mirror is `client/src/net/table.ts`.

use std::collections::BTreeMap;

pub use kappa_proto::QPose;
use kappa_proto::snapshot::{PlayerRecord, RockSize};

/// Snapshot tables kept for deltas by a [`crate::Publisher`] and as baselines by an
/// [`crate::Assembler`] (4 s at 30 Hz); an older baseline gets a keyframe.
pub const HISTORY: usize = 120;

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
    /// The quantized pose at the anchor tick (SPEC §6.1).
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
