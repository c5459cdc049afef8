//! The mailbox between a match and one client's session: no sockets and no tasks, only shared
//! memory that the match fills and the session's writer empties.
//!
//! - [`outbox`]: the snapshots and control messages queued for the writer, and what the match
//!   reads back (taken, acknowledged, keyframe wanted).
//! - [`closer`]: ends a session with a last message.
//! - [`ClientLink`] pairs them: the match's handles on one client; [`kick`] closes it with a
//!   `Kick`.

pub mod closer;
pub mod outbox;

use std::sync::Arc;

use bytes::Bytes;
use kappa_proto::msg::ServerMsg;

pub use closer::{Closer, Side};
pub use outbox::{OUTBOX_BATCHES, Outbox, Pending, Plan, SnapshotSlot};

/// The match's handles on one client.
#[derive(Clone, Debug)]
pub struct ClientLink {
    /// Snapshots and control messages to the client, and its delivery state.
    pub outbox: Arc<Outbox>,
    /// Ends the session.
    pub closer: Closer,
}

/// Kick a client: its writer sends the `Kick`, then closes.
pub fn kick(link: &ClientLink, code: u16, text: &str) {
    match (ServerMsg::Kick { code, text }).encode_vec() {
        Ok(b) => link.closer.close_with(Bytes::from(b)),
        Err(_) => link.closer.close(),
    }
}
