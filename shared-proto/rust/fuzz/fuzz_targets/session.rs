//! The connection state machine (`kappa_proto::session::ServerSession`) under arbitrary frame
//! sequences: it never panics, a violation closes it for good, and admission only follows a Join.
//!
//! Input format: a sequence of records `[kind: u8][dt: u16 LE][len: u8][len bytes]`; kind % 4 is
//! 0 binary, 1 text, 2 control, 3 "the match admits (role = len % 2)". Seeds are in
//! fuzz/corpus/session.
//!
//! Run with (from shared-proto/rust)
//! ```text
//! cargo +nightly fuzz run session fuzz/work/session fuzz/corpus/session -- -runs=1000000
//! ```
#![no_main]

use kappa_proto::msg::Role;
use kappa_proto::session::{Action, Frame, Reason, ServerSession};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let url_role = match data.first().map(|b| b % 3) {
        Some(0) => Some(Role::Player),
        Some(1) => Some(Role::Spectator),
        _ => None,
    };
    let mut s = ServerSession::new(url_role, None, 0);
    let mut now = 0u64;
    let mut rest = data.get(1..).unwrap_or(&[]);
    let mut closed = false;
    let mut asked_join = false;
    while rest.len() >= 4 {
        let kind = rest[0] % 4;
        let dt = u64::from(u16::from_le_bytes([rest[1], rest[2]]));
        let len = usize::from(rest[3]).min(rest.len() - 4);
        let body = &rest[4..4 + len];
        rest = &rest[4 + len..];
        now += dt;
        if kind == 3 {
            s.admitted(if len % 2 == 0 { Role::Player } else { Role::Spectator });
            if !asked_join {
                assert_eq!(s.role(), None, "admitted without a Join");
            }
            continue;
        }
        let frame = match kind {
            0 => Frame::Binary(body),
            1 => Frame::Text,
            _ => Frame::Control,
        };
        match s.on_frame(now, frame) {
            Ok(a) => {
                assert!(!closed, "a closed session accepted a frame");
                if let Action::Join { .. } = a {
                    assert!(!asked_join, "two Joins accepted");
                    asked_join = true;
                }
                if let Action::Input { .. } = a {
                    assert_eq!(s.role(), Some(Role::Player), "input accepted from a non-player");
                }
            }
            Err(v) => {
                if closed {
                    assert_eq!(v.reason, Reason::Closed);
                }
                closed = true;
                assert!(s.is_closed());
            }
        }
    }
});
