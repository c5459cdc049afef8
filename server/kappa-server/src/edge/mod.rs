//! # The public edge
//!
//! What stands between the internet and the game: one abuser must not deny the game to anyone
//! else (docs/OPERATIONS.md, "The public edge", lists every limit and timeout and its flag).
//!
//! - [`settings`]: the flags and their defaults.
//! - [`client_ip`]: who a request comes from (peer address or a trusted proxy's
//!   `X-Forwarded-For`), keyed per IPv4 address or IPv6 /64.
//! - [`bucket`]: a token bucket, time as an argument.
//! - [`limits`]: the per-client table (buckets, connection and session counts, idle expiry),
//!   the refusals (429 + `Retry-After` + JSON naming the limit) and their bounded log.
//! - [`origin`]: which page origins may open WebSocket sessions.
//! - [`headers`]: security headers, the static client's cache headers and compression.
//! - [`serve`]: the accept loop: per-client connection limit, header-read/idle timeout,
//!   graceful shutdown.

pub mod bucket;
pub mod client_ip;
pub mod headers;
pub mod limits;
pub mod origin;
pub mod serve;
pub mod settings;

pub use limits::{Limit, Refusal};
pub use settings::EdgeConfig;
