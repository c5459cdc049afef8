//! The transports a session runs over, behind one small interface, so that [`crate::session`]
//! (the `Join` handshake, limits, the reader and the writer) is written once.
//!
//! - [`Inbound`] / [`Outbound`]: the two halves a session needs — the next client message, and
//!   control messages (reliable), snapshot parts (as the transport delivers them best), a flush
//!   and a last message before the close.
//! - [`ws`]: WebSocket (axum): everything on one ordered TCP stream.
//! - [`wt`]: WebTransport over HTTP/3 (`wtransport`): control on one reliable bidirectional
//!   stream in length-prefixed frames (SPEC §1.1), snapshots and inputs as datagrams; its
//!   listener (`--wt-listen`) with the same edge limits as the WebSocket upgrade.
//! - [`cert`]: the WebTransport identity: a short-lived self-signed certificate (its SHA-256
//!   for the browser's `serverCertificateHashes`) or `--tls-cert`/`--tls-key`.

pub mod cert;
pub mod ws;
pub mod wt;

use std::future::Future;

use bytes::Bytes;

/// A protocol violation: the SPEC error code and a text for the client.
#[derive(Debug)]
pub struct Violation {
    /// SPEC §5 code.
    pub code: u16,
    /// For the client and the log.
    pub text: String,
}

impl Violation {
    /// A violation with `code`.
    pub fn new(code: u16, text: impl Into<String>) -> Self {
        Self {
            code,
            text: text.into(),
        }
    }
}

/// One unit the client sent, as the session's state machine sees it.
#[derive(Debug)]
pub enum Incoming {
    /// A protocol message (a WebSocket binary frame, a stream frame, a datagram).
    Binary(Bytes),
    /// A WebSocket text frame: not part of the protocol.
    Text,
    /// A WebSocket ping or pong (answered by the transport).
    Control,
}

/// What a transport is called in metrics and logs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// WebSocket.
    Ws,
    /// WebTransport.
    Wt,
}

impl Kind {
    /// The `transport` label: `ws` or `wt`.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Ws => "ws",
            Self::Wt => "wt",
        }
    }
}

/// The reading half of a session's transport.
pub trait Inbound: Send {
    /// The next thing the client sent; `Ok(None)` when it closed or went away.
    fn next(&mut self) -> impl Future<Output = Result<Option<Incoming>, Violation>> + Send;
}

/// The writing half of a session's transport.
pub trait Outbound: Send + 'static {
    /// Queue a message that must arrive (Welcome, Roster, Events, Pong); `false` when the
    /// connection is gone.
    fn control(&mut self, msg: Bytes) -> impl Future<Output = bool> + Send;
    /// Queue one snapshot part (WebTransport: a datagram when it fits the path).
    fn snapshot(&mut self, part: Bytes) -> impl Future<Output = bool> + Send;
    /// Hand everything queued to the network.
    fn flush(&mut self) -> impl Future<Output = bool> + Send;
    /// Send `last` (a `Kick` or `Error`, with its code) if any, then close.
    fn finish(self, last: Option<(Bytes, u16)>) -> impl Future<Output = ()> + Send;
}
