//! # kappa-replay-wasm: the replay viewer's engine
//!
//! `kappa-sim` re-running a `.kreplay` (through [`kappa_sim::Playback`], the loop the replay
//! tool runs too), with state checkpoints for seeking, the check of the hashes the server
//! recorded, the timeline's markers, and the wire messages a spectator of the live match
//! would have received (the `Welcome`, snapshots by `kappa_net::Publisher`, `Events` by
//! `kappa_net::messages`), so the browser feeds them to the same pipeline as a live match.
//! It opens a spectator's live log as well (`kappa_sim::livelog`: re-run from the revealed
//! keys, never a seed), extendable as the match goes on: the instant replay of a live match.
//! Built for `wasm32-unknown-unknown` by `make wasm` (profile `wasm`) and loaded by
//! `client/src/replay/engine.ts`; the same code runs natively in its tests.
//!
//! ## Layout
//! - [`engine`]: [`Engine`]: open a replay or a live log (scan, checkpoints, markers, hash
//!   checks), extend a live log, step, seek, the queued messages.
//! - [`info`]: the replay's facts and its players' recorded names as JSON for the page.
//! - [`abi`] (the exports): the plain `extern "C"` functions `kr_*` over numbered engines and
//!   module-owned buffers.
//!
//! Binary: `kappa-replay-hashes FILE` (native) prints the state hash every second of a replay
//! as JSON, the reference the WASM engine's bit-exactness test compares with.

pub mod abi;
pub mod engine;
pub mod info;

pub use engine::{CHECKPOINT_TICKS, Engine, Marker, MarkerKind, Verification};
