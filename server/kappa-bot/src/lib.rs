//! # kappa-bot: headless clients and the soak harness
//!
//! Bots are real clients of the real server: they open `GET /ws/{id}`, send `Join`, decode every
//! message with `kappa-proto`, apply every snapshot part with `kappa-net`'s [`Assembler`]
//! (acknowledging each table, asking for a keyframe with `Ack 0` when one does not apply), and —
//! as players — steer with the inputs a person would press, sent for the estimated server tick
//! plus a lead with every unacknowledged input repeated (SPEC §3). While they play they watch
//! for what a person would notice: a stalled stream, a snapshot that does not decode or apply,
//! an entity that jumps. They record the `(tick, hash)` pairs the snapshots carry so that the
//! soak can re-run each match's replay offline and compare (a mismatch is a desync).
//!
//! [`Assembler`]: kappa_net::Assembler
//!
//! ## Layout
//! - [`client`]: [`Bot`] — one session (player or spectator) and its [`BotStats`].
//! - [`conn`]: [`conn::Conn`] — the connection under it, WebSocket or WebTransport
//!   (`--transport ws|wt`).
//! - [`pilot`]: [`Pilot`] — the steering: nearest rock along the geodesic, dodge, thrust, fire,
//!   read from the reference tables alone.
//! - [`inputs`]: [`InputQueue`] (unacknowledged inputs) and [`TickClock`] (the server tick
//!   estimated from snapshot ticks).
//! - [`checks`]: [`JumpCheck`] — a reference's prediction against the next reference.
//! - [`feel`]: [`feel::Feel`] — what a player feels: snapshot gaps, held frames, own-ship
//!   corrections, input-to-effect latency ([`feel::FeelFigures`]).
//! - [`process`]: [`ServerProcess`] — the real `kappa-server` binary as a child on 127.0.0.1
//!   (free port, temp data dir, log file, RSS from `/proc`, SIGTERM).
//! - [`prom`]: a small parser of the Prometheus text exposition and histogram quantiles.
//! - [`verify`]: re-runs a replay with `Replay::play_with` against the hashes the bots saw.
//! - [`soak`]: the `kappa-soak` run — [`soak::args`] (the command line), then one module per
//!   phase: the child server and the matches, the bots, sampling `/metrics`, replay
//!   verification, thresholds, and the run that strings them together.
//! - [`linkbench`]: the `kappa-bench-link` run — the standard match over the emulated link
//!   (kappa-link) per cell of round trip × loss × jitter × transport, its table and chart.
//! - [`report`]: its JSON report ([`report::Report`], [`report::figures`]), the text summary
//!   ([`report::summary`]) and the SVG chart ([`report::chart`]).
//!
//! ## Errors
//! Per-message conditions (a snapshot that does not apply, a refused join) are typed values
//! ([`ConnectError`], [`End`], counters in [`BotStats`]); `anyhow` appears only in [`soak`] and
//! [`process`], at the edge where a failure ends the run and is reported to a person.
//!
//! ## Network
//! Nothing here picks an address: the soak's own server listens on 127.0.0.1, and `--server`
//! targets exactly the URL it is given. The link bench uses only the private addresses inside
//! the two network namespaces kappa-link creates (and removes) for each cell. Every loop is
//! bounded by a deadline.

pub mod checks;
pub mod client;
pub mod conn;
pub mod feel;
pub mod inputs;
pub mod linkbench;
pub mod pilot;
pub mod process;
pub mod prom;
pub mod report;
pub mod soak;
pub mod verify;

pub use checks::JumpCheck;
pub use client::{Bot, BotConfig, BotStats, ConnectError, End};
pub use inputs::{InputQueue, TickClock};
pub use pilot::Pilot;
pub use process::ServerProcess;
