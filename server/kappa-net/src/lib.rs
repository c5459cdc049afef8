//! # kappa-net: references, prediction and snapshot deltas
//!
//! The layer between `kappa-sim`'s float state and `kappa-proto`'s integer messages
//! (`shared-proto/SPEC.md` §4.2, §6). The server publishes, for every entity, a **reference** — a
//! quantized state at an anchor tick — and every receiver predicts the entity's motion from it:
//! rocks and bullets by the exact geodesic flow, ships by the game's own ship integrator with the
//! reference's buttons held. A reference is re-issued only when the truth leaves its prediction,
//! so an entity that moves as predicted costs nothing on the wire, whatever its speed.
//!
//! # Layout
//! The modules mirror the TypeScript client's `client/src/net/` (`table.ts`, `predict.ts`).
//! - [`table`]: [`Reference`] (with [`RefBody`] and [`QPose`]) and [`Table`], the quantized
//!   state of one entity and of a whole match at a snapshot tick (SPEC §4.2, §6.4).
//! - [`quant`]: what the wire's integers mean on a surface: ρ, [`QPose`] ↔ isometry (with
//!   reduction into the domain), velocities, surface codes ↔ `kappa_geom::SurfaceKind`.
//! - [`predict`]: [`Predictor`] and [`Predicted`], dequantization and prediction (SPEC §6.3).
//! - [`records`]: references ↔ snapshot records (absolute or residual), and [`table_crc`].
//! - [`publisher`] (server): [`Publisher`] keeps the table up to date from a `World`, its recent
//!   history, and encodes keyframes and deltas against any baseline in it.
//! - [`assembler`] (receivers: bots, tests): [`Assembler`] applies snapshot parts to a baseline
//!   table and checks the CRC ([`ApplyError`]).
//! - [`messages`]: the match messages built from simulation values: [`messages::welcome`],
//!   [`messages::wire_event`] (sim events → wire events), [`messages::events_messages`].
//! - [`wire`]: the `Welcome`'s match data: [`wire_constants`] and [`shapes`].
//!
//! Binary: `kappa-net-vectors [--check] shared-proto/vectors/net.json` (feature `vectors`, on by
//! default and off for the crates that depend on this one).

pub mod assembler;
pub mod messages;
pub mod predict;
pub mod publisher;
pub mod quant;
pub mod records;
pub mod table;
pub mod wire;

pub use assembler::{ApplyError, Assembler};
pub use predict::{Predicted, Predictor};
pub use publisher::{HEADING_TOLERANCE, Publisher, REF_TOLERANCE_FOR_TESTS, VELOCITY_TOLERANCE};
pub use quant::{surface_code, surface_kind};
pub use records::table_crc;
pub use table::{HISTORY, QPose, RefBody, Reference, Table};
pub use wire::{shapes, wire_constants};
