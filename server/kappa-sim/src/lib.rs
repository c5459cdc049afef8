//! # kappa-sim: the deterministic κ-generic Asteroids simulation
//!
//! A pure library: no async, no clock, no I/O (the `kappa-sim` binary alone reads and writes
//! files; it and its argument parser, clap, are the `cli` feature, on by default and off for the
//! crates that use the library). [`World::step`] advances one fixed tick of 1/60 s on whichever surface the match is
//! played on — the flat torus (κ = 0), the elliptic plane RP² (κ = +1, non-orientable) or the
//! genus-2 octagon (κ = −1) — with one code path: the [`kappa_geom::Surface`] is a value. The
//! math is `shared/GEOMETRY.md` (§5 motion, §6 integrators, §7 surfaces).
//!
//! ## Conventions
//! - Poses and body velocities as in `kappa-geom`: a pose `P` places a body (`P(0)` position,
//!   `2 arg α` heading, parity = mirrored); body motion multiplies on the right
//!   (`P ← P·exp(hξ)`), the surface's deck maps on the left. Every pose is renormalised and
//!   reduced into the fundamental domain D after every step.
//! - Body velocities are in the body frame (Re forward, Im to the body's own left), so they are
//!   untouched by reductions, and controls act in the ship's own frame: after an RP² crossing
//!   mirrors a ship (its parity is state), LEFT still turns it toward its own left.
//! - Lengths are metric (curvature radius 1), times in ticks or seconds; every constant lives
//!   once in [`config`].
//!
//! ## Layout
//! - [`config`]: every game constant with its unit; [`MatchConfig`] (surface, PvP, friendly
//!   fire, lives, waves, free-body integrator, PvP round limits).
//! - [`input`]: [`PlayerId`], [`Buttons`], [`Input`] (tick + player + buttons).
//! - [`entity`]: [`EntityId`], [`EntityKind`], [`RockSize`], the read-only [`EntityView`] and
//!   [`PlayerView`].
//! - [`event`]: [`Event`]s emitted per step (spawn, destroy, split, death, score, wave, join,
//!   leave, round ended / standings / round started).
//! - [`round`]: the rounds' vocabulary: [`RoundPhase`], [`RoundEndReason`], per-player
//!   [`RoundStats`], the read-only [`RoundView`] (the rules are in `world/rounds.rs`).
//! - [`world`]: [`World`]: the state, `join`/`leave`/`step`, read access, `state_hash`; one
//!   file per concern (players and spawning, motion, collision resolution, waves, rounds,
//!   views, scenario set-up, the state hash).
//! - [`integrate`]: exact geodesic flow, the ship's Strang splitting (§6.7), VI1 (§6.1),
//!   VImid (§6.2), RK4; [`Integrator`] selects the free-body scheme.
//! - `reduce` (private): the step's reduction fast path (inscribed circle, then every side test
//!   in one pass, then the kernel), bit for bit `Surface::try_reduce_pose`.
//! - `tables` (private): the per-surface tables built once: the side tests of D (for `reduce`
//!   and `collide`) and the broad phase's candidate, image-normal, class and grid tables.
//! - `collide` (private): the broad phase (per-side ghost candidates + chart grid) and the
//!   naive all-pairs × all-images baseline; [`CollisionMode`] picks one.
//! - `bytes` (private): the one byte reader of the replay and live-log formats.
//! - `chart` (private): the chart circles of geodesic disks that the broad phase culls with.
//! - [`replay`]: the streamed binary replay format (`REPLAY.md`, v4: checksummed frames with
//!   state hashes and the players' names, parseable up to the last complete frame; v3 read), [`replay::parse`] (never panics),
//!   [`replay::Recorder`] (yields the bytes to append as the match runs), [`Replay::play`]
//!   (checks every recorded hash).
//! - [`playback`]: [`Playback`], a replay re-run one step at a time (the viewer's and
//!   [`Replay::play_with`]'s loop), seeded or from revealed keys.
//! - [`livelog`]: a spectator's live log as the client's "KLIVELOG" bytes
//!   ([`livelog::parse`], never panics) and its re-simulation from the revealed keys alone,
//!   checking the logged hashes ([`livelog::LiveLog::play`]).
//! - [`bot`]: deterministic built-in bots.
//! - [`scenario`]: ready-made worlds for benches and tests: the standard benchmark match, a bot
//!   match ([`scenario::bot_match`], [`scenario::step_bots`]).
//! - [`accuracy`]: the integrator accuracy table of §6.5.
//! - [`rng`]: the match's randomness: one short ChaCha8 stream per draw, keyed by a PRF of
//!   the seed ([`rng::derive_key`]); [`KeySource`] (seeded, or revealed keys for a spectator's
//!   re-simulation) and [`NeedsKey`].
//!
//! ## Determinism
//! The same config, seed and inputs give bit-identical states on every run and platform:
//! transcendentals come from the pure-Rust `libm` (through `kappa-geom`), every formula has a
//! fixed operation order (Rust never contracts to FMA), every draw's stream is ChaCha8 keyed per draw with
//! floats made here, entities live in id-ordered vectors, and no hash map is iterated.

pub mod accuracy;
pub mod bot;
mod bytes;
mod chart;
mod collide;
pub mod config;
pub mod entity;
pub mod event;
pub mod input;
pub mod integrate;
pub mod livelog;
pub mod playback;
mod reduce;
pub mod replay;
pub mod rng;
pub mod round;
pub mod scenario;
mod tables;
pub mod world;

pub use collide::CollisionMode;
pub use config::MatchConfig;
pub use entity::{EntityId, EntityKind, EntityView, PlayerView, RockSize};
pub use event::{DestroyCause, Event, Killer};
pub use input::{Buttons, Input, PlayerId};
pub use integrate::Integrator;
pub use playback::Playback;
pub use replay::{Recorder, Replay, ReplayError};
pub use rng::{KeyId, KeyKind, KeySource, NeedsKey, RevealedKey, RevealedKeys};
pub use round::{RoundEndReason, RoundPhase, RoundStats, RoundView};
pub use world::{ConfigError, PlayerError, World};
