//! The server side of one connection as a pure state machine (SPEC §2, §3, §5): frames and
//! the time in, events or a violation out. No I/O and no clock — the caller passes the time — so
//! it is unit-tested and fuzzed directly (`fuzz/fuzz_targets/session.rs`), and the async session
//! in `kappa-server` is only plumbing around it.
//!
//! States: **awaiting Join** → (the match accepts) **joined** (player or spectator) → **closed**.
//! The first violation closes the machine; every later frame is refused with the same code.

use crate::consts::{
    ERR_BAD_MESSAGE, ERR_FLOOD, ERR_JOIN_EXPECTED, ERR_NOT_ALLOWED, ERR_OVERSIZE,
    MAX_CLIENT_MESSAGE_BYTES, MAX_MESSAGES_PER_SECOND, MESSAGE_BURST, TOKEN_BYTES,
};
use crate::error::DecodeError;
use crate::msg::{ClientMsg, Role, Token};

/// One WebSocket frame as the transport delivers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame<'a> {
    /// A binary frame: one protocol message.
    Binary(&'a [u8]),
    /// A text frame: not part of the protocol.
    Text,
    /// A ping or pong control frame (answered by the transport).
    Control,
}

/// What a frame means for the server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Action<'a> {
    /// The handshake: ask the match to admit this connection, then call
    /// [`ServerSession::admitted`] (or close with the match's refusal).
    Join {
        /// Player or spectator.
        role: Role,
        /// A rejoin token, or `None` for a new slot.
        token: Option<Token>,
        /// The display name (validated).
        name: &'a str,
    },
    /// A player's inputs: `buttons[i]` is for tick `tick − len + 1 + i`.
    Input {
        /// The newest input's tick.
        tick: u32,
        /// 1..=32 button bytes.
        buttons: &'a [u8],
    },
    /// The client received the snapshot of `tick` (0: wants a keyframe).
    Ack {
        /// A snapshot tick.
        tick: u32,
    },
    /// Answer with `Pong { nonce }`.
    Ping {
        /// The client's nonce, sent back unchanged in the `Pong`.
        nonce: u32,
    },
    /// Nothing to do (a control frame, or a message while waiting for admission that is
    /// harmless to drop).
    None,
}

/// A protocol violation: the SPEC §5 code to answer with (then close).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Violation {
    /// An `ERR_*` code.
    pub code: u16,
    /// Why, for logs and the Error text.
    pub reason: Reason,
}

/// Why a frame violated the protocol.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reason {
    /// The message did not decode.
    Decode(DecodeError),
    /// A text frame.
    TextFrame,
    /// Larger than `MAX_CLIENT_MESSAGE_BYTES`.
    Oversize,
    /// More than the message rate allows.
    Flood,
    /// The first message was not `Join`, or `Join` came twice.
    JoinExpected,
    /// A message other than `Join` before admission.
    NotAdmitted,
    /// `Input` from a spectator.
    SpectatorInput,
    /// `Join` disagrees with the role or name of the URL.
    UrlMismatch,
    /// The machine was already closed by an earlier violation.
    Closed,
}

impl core::fmt::Display for Reason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Decode(e) => write!(f, "{e}"),
            Self::TextFrame => f.write_str("text frames are not part of the protocol"),
            Self::Oversize => write!(f, "message larger than {MAX_CLIENT_MESSAGE_BYTES} bytes"),
            Self::Flood => write!(f, "more than {MAX_MESSAGES_PER_SECOND} messages per second"),
            Self::JoinExpected => f.write_str("the first message must be Join, and only once"),
            Self::NotAdmitted => f.write_str("message before the Join was answered"),
            Self::SpectatorInput => f.write_str("spectators send no input"),
            Self::UrlMismatch => f.write_str("Join differs from the URL's role or name"),
            Self::Closed => f.write_str("the session is closed"),
        }
    }
}

impl Violation {
    const fn new(code: u16, reason: Reason) -> Self {
        Self { code, reason }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    AwaitJoin,
    AwaitAdmission,
    Joined(Role),
    Closed(u16),
}

/// The server's view of one connection.
#[derive(Clone, Debug)]
pub struct ServerSession {
    state: State,
    url_role: Option<Role>,
    url_name: Option<String>,
    /// Token bucket: tokens ×1000 (integer arithmetic, so the machine is exact and fuzzable).
    milli_tokens: u64,
    /// Time of the last refill, µs.
    last_us: u64,
}

/// Token-bucket capacity ×1000.
const BUCKET_MILLI: u64 = MESSAGE_BURST as u64 * 1000;

impl ServerSession {
    /// A new connection whose URL asked for `url_role` and `url_name` (each optional), at time
    /// `now_us` (µs, any origin, non-decreasing).
    #[must_use]
    pub fn new(url_role: Option<Role>, url_name: Option<&str>, now_us: u64) -> Self {
        Self {
            state: State::AwaitJoin,
            url_role,
            url_name: url_name.map(str::to_owned),
            milli_tokens: BUCKET_MILLI,
            last_us: now_us,
        }
    }

    /// The role once admitted.
    #[must_use]
    pub fn role(&self) -> Option<Role> {
        match self.state {
            State::Joined(r) => Some(r),
            _ => None,
        }
    }

    /// Whether a violation closed the machine.
    #[must_use]
    pub fn is_closed(&self) -> bool {
        matches!(self.state, State::Closed(_))
    }

    /// The match admitted the connection with `role`.
    pub fn admitted(&mut self, role: Role) {
        if self.state == State::AwaitAdmission {
            self.state = State::Joined(role);
        }
    }

    fn fail(&mut self, code: u16, reason: Reason) -> Violation {
        self.state = State::Closed(code);
        Violation::new(code, reason)
    }

    fn take_token(&mut self, now_us: u64) -> bool {
        let dt = now_us.saturating_sub(self.last_us);
        self.last_us = self.last_us.max(now_us);
        // MAX_MESSAGES_PER_SECOND tokens per 10⁶ µs, ×1000 for milli-tokens.
        let refill = dt.saturating_mul(u64::from(MAX_MESSAGES_PER_SECOND)) / 1000;
        self.milli_tokens = self.milli_tokens.saturating_add(refill).min(BUCKET_MILLI);
        if self.milli_tokens >= 1000 {
            self.milli_tokens -= 1000;
            true
        } else {
            false
        }
    }

    /// Process one frame at time `now_us`.
    ///
    /// # Errors
    /// A [`Violation`]: answer `Error { code }` and close. The machine stays closed.
    pub fn on_frame<'a>(&mut self, now_us: u64, frame: Frame<'a>) -> Result<Action<'a>, Violation> {
        if let State::Closed(code) = self.state {
            return Err(Violation::new(code, Reason::Closed));
        }
        let bytes = match frame {
            Frame::Control => return Ok(Action::None),
            Frame::Text => return Err(self.fail(ERR_BAD_MESSAGE, Reason::TextFrame)),
            Frame::Binary(b) => b,
        };
        if !self.take_token(now_us) {
            return Err(self.fail(ERR_FLOOD, Reason::Flood));
        }
        if bytes.len() > MAX_CLIENT_MESSAGE_BYTES {
            return Err(self.fail(ERR_OVERSIZE, Reason::Oversize));
        }
        let msg = match ClientMsg::decode(bytes) {
            Ok(m) => m,
            Err(e) => return Err(self.fail(e.error_code(), Reason::Decode(e))),
        };
        match (self.state, msg) {
            (
                State::AwaitJoin,
                ClientMsg::Join {
                    role, token, name, ..
                },
            ) => {
                let url_ok = self.url_role.is_none_or(|r| r == role)
                    && self.url_name.as_deref().is_none_or(|n| n == name);
                if !url_ok {
                    return Err(self.fail(ERR_BAD_MESSAGE, Reason::UrlMismatch));
                }
                self.state = State::AwaitAdmission;
                let token = (token != [0; TOKEN_BYTES]).then_some(token);
                Ok(Action::Join { role, token, name })
            }
            (State::AwaitJoin, _) => Err(self.fail(ERR_JOIN_EXPECTED, Reason::JoinExpected)),
            (State::AwaitAdmission | State::Joined(_), ClientMsg::Join { .. }) => {
                Err(self.fail(ERR_JOIN_EXPECTED, Reason::JoinExpected))
            }
            (State::AwaitAdmission, _) => Err(self.fail(ERR_JOIN_EXPECTED, Reason::NotAdmitted)),
            (State::Joined(role), ClientMsg::Input { tick, buttons, .. }) => {
                if role == Role::Player {
                    Ok(Action::Input { tick, buttons })
                } else {
                    Err(self.fail(ERR_NOT_ALLOWED, Reason::SpectatorInput))
                }
            }
            (State::Joined(_), ClientMsg::Ack { tick }) => Ok(Action::Ack { tick }),
            (State::Joined(_), ClientMsg::Ping { nonce }) => Ok(Action::Ping { nonce }),
            (State::Closed(code), _) => Err(Violation::new(code, Reason::Closed)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::consts::PROTOCOL_VERSION;

    fn join(role: Role, name: &str) -> Vec<u8> {
        ClientMsg::Join {
            version: PROTOCOL_VERSION,
            role,
            token: [0; TOKEN_BYTES],
            name,
        }
        .encode_vec()
        .expect("encodes")
    }

    fn input() -> Vec<u8> {
        ClientMsg::Input {
            seq: 1,
            tick: 10,
            buttons: &[4],
        }
        .encode_vec()
        .expect("encodes")
    }

    #[test]
    fn handshake_then_messages() {
        let mut s = ServerSession::new(Some(Role::Player), Some("ada"), 0);
        let j = join(Role::Player, "ada");
        assert!(matches!(
            s.on_frame(0, Frame::Binary(&j)),
            Ok(Action::Join {
                role: Role::Player,
                token: None,
                name: "ada"
            })
        ));
        // Before admission nothing else is accepted.
        let mut early = s.clone();
        assert_eq!(
            early.on_frame(1, Frame::Binary(&input())).unwrap_err().code,
            ERR_JOIN_EXPECTED
        );
        s.admitted(Role::Player);
        assert_eq!(s.role(), Some(Role::Player));
        let i = input();
        assert!(matches!(
            s.on_frame(2, Frame::Binary(&i)),
            Ok(Action::Input { tick: 10, .. })
        ));
        assert_eq!(s.on_frame(3, Frame::Control), Ok(Action::None));
        assert_eq!(
            s.on_frame(4, Frame::Binary(&j)).unwrap_err().code,
            ERR_JOIN_EXPECTED
        );
        // Closed for good.
        assert_eq!(
            s.on_frame(5, Frame::Binary(&i)).unwrap_err().reason,
            Reason::Closed
        );
    }

    #[test]
    fn each_violation_has_its_code() {
        let fresh = || ServerSession::new(Some(Role::Spectator), None, 0);
        assert_eq!(
            fresh().on_frame(0, Frame::Text).unwrap_err().code,
            ERR_BAD_MESSAGE
        );
        assert_eq!(
            fresh()
                .on_frame(0, Frame::Binary(&input()))
                .unwrap_err()
                .code,
            ERR_JOIN_EXPECTED
        );
        let big = vec![1u8; MAX_CLIENT_MESSAGE_BYTES + 1];
        assert_eq!(
            fresh().on_frame(0, Frame::Binary(&big)).unwrap_err().code,
            ERR_OVERSIZE
        );
        let j = join(Role::Player, "x");
        assert_eq!(
            fresh().on_frame(0, Frame::Binary(&j)).unwrap_err().reason,
            Reason::UrlMismatch
        );
        let mut spec = fresh();
        let j = join(Role::Spectator, "x");
        spec.on_frame(0, Frame::Binary(&j)).expect("join");
        spec.admitted(Role::Spectator);
        assert_eq!(
            spec.on_frame(1, Frame::Binary(&input())).unwrap_err().code,
            ERR_NOT_ALLOWED
        );
        assert_eq!(
            fresh()
                .on_frame(0, Frame::Binary(&[0x7f]))
                .unwrap_err()
                .code,
            crate::consts::ERR_UNKNOWN_TYPE
        );
    }

    #[test]
    fn flood_is_limited_and_refills() {
        let mut s = ServerSession::new(None, None, 0);
        let j = join(Role::Spectator, "x");
        s.on_frame(0, Frame::Binary(&j)).expect("join");
        s.admitted(Role::Spectator);
        let ping = ClientMsg::Ping { nonce: 1 }.encode_vec().expect("encodes");
        // The burst (minus the Join) at one instant is fine …
        for _ in 1..MESSAGE_BURST {
            s.on_frame(0, Frame::Binary(&ping))
                .expect("within the burst");
        }
        // … one more is a flood.
        let mut over = s.clone();
        assert_eq!(
            over.on_frame(0, Frame::Binary(&ping)).unwrap_err().code,
            ERR_FLOOD
        );
        // After 1 s, MAX_MESSAGES_PER_SECOND more are allowed.
        for _ in 0..MAX_MESSAGES_PER_SECOND {
            s.on_frame(1_000_000, Frame::Binary(&ping))
                .expect("refilled");
        }
        assert_eq!(
            s.on_frame(1_000_000, Frame::Binary(&ping))
                .unwrap_err()
                .code,
            ERR_FLOOD
        );
    }
}
