//! The messages between the sessions and a match task: [`Command`]s to the match (join, inputs,
//! leave, shutdown) and what a join answers ([`Joined`] or a [`Refusal`]). The match task
//! (`match_task`) receives them and hands them to the game (`game`).

use bytes::Bytes;
use kappa_proto::msg::{Role, Token};
use tokio::sync::oneshot;

use crate::mailbox::ClientLink;

/// A connection's id, unique within the server.
pub type ConnId = u64;

/// What a successful join returns to the session.
#[derive(Debug)]
pub struct Joined {
    /// The encoded `Welcome`.
    pub welcome: Bytes,
    /// The player's slot (`None` for a spectator).
    pub slot: Option<u8>,
}

/// Why a join was refused: an SPEC §5 code and a text for the client.
#[derive(Clone, Debug)]
pub struct Refusal {
    /// `ERR_*` code.
    pub code: u16,
    /// Human-readable reason.
    pub text: String,
}

/// A request to join.
#[derive(Debug)]
pub struct JoinRequest {
    /// The connection.
    pub conn: ConnId,
    /// Player or spectator.
    pub role: Role,
    /// Display name (already validated).
    pub name: String,
    /// A rejoin token, or `None` for a new slot.
    pub token: Option<Token>,
    /// How the match reaches the client.
    pub link: ClientLink,
    /// The answer.
    pub reply: oneshot::Sender<Result<Joined, Refusal>>,
}

/// Messages to a match task.
#[derive(Debug)]
pub enum Command {
    /// A connection wants to join.
    Join(JoinRequest),
    /// A player's inputs for ticks `tick − buttons.len() + 1 ..= tick`.
    Input {
        /// From.
        conn: ConnId,
        /// The newest input's tick.
        tick: u32,
        /// Buttons, oldest first (validated: bits 4–7 zero).
        buttons: Vec<u8>,
    },
    /// A connection ended.
    Leave {
        /// Which.
        conn: ConnId,
    },
    /// The server is stopping: finish the tick, kick everyone, write the replay, end.
    Shutdown,
}
