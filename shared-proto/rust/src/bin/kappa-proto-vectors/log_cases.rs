//! The `MatchLog` cases of `proto.json` (SPEC §4.6), appended after the other server cases:
//! three valid logs (a first chunk with the config, a later chunk, an empty stretch) and the
//! malformed bytes made by editing the first one's encoding at the offsets named below.

use kappa_proto::{
    DecodeError as E, List, LogConfig, LogHash, LogKey, LogOp, LogRecord, MatchLog, ServerMsg,
    SurfaceCode,
};

use crate::{Cases, Dir};

const RECORDS: [LogRecord; 3] = [
    LogRecord {
        tick: 120,
        slot: 0,
        op: LogOp::Join,
    },
    LogRecord {
        tick: 120,
        slot: 0,
        op: LogOp::Buttons(0x0C),
    },
    LogRecord {
        tick: 131,
        slot: 5,
        op: LogOp::Leave,
    },
];

const fn counting_key() -> [u8; 32] {
    let mut k = [0u8; 32];
    let mut i = 0;
    while i < 32 {
        k[i] = i as u8;
        i += 1;
    }
    k
}

const KEYS: [LogKey; 2] = [
    LogKey {
        tick: 120,
        kind: 2,
        n: 0,
        key: [0x11; 32],
    },
    LogKey {
        tick: 140,
        kind: 1,
        n: 3,
        key: counting_key(),
    },
];

const HASHES: [LogHash; 1] = [LogHash {
    tick: 150,
    hash: 0x0123_4567_89ab_cdef,
}];

/// The first chunk: ticks 120..150 with the config. Its byte offsets: 1 from, 5 to, 9 flags,
/// 10 surface, 11 config flags, 22 record count, records at 24 (op 28), 29 (buttons 34) and 35
/// (op 39), key count 40, keys at 41 (kind 45) and 82, hash count 123, hash at 124.
const FIRST: MatchLog<'static> = MatchLog {
    from: 120,
    to: 150,
    config: Some(LogConfig {
        surface: SurfaceCode::TORUS,
        flags: 0x04,
        lives: 3,
        integrator: 0,
        round_ticks: 0,
        score_limit: 0,
    }),
    records: List::from_slice(&RECORDS),
    keys: List::from_slice(&KEYS),
    hashes: List::from_slice(&HASHES),
};

/// A change to the first chunk's bytes: one byte, a run, the last byte dropped, a zero appended.
enum Edit {
    Set(usize, u8),
    Splice(usize, &'static [u8]),
    DropLast,
    Append,
}

const MALFORMED: [(&str, Edit, E); 15] = [
    ("log_to_before_from", Edit::Set(5, 0), E::BadValue),
    ("log_flags_reserved", Edit::Set(9, 3), E::ReservedBits),
    ("log_surface_3", Edit::Set(10, 3), E::BadValue),
    (
        "log_config_flags_reserved",
        Edit::Set(11, 0x0C),
        E::ReservedBits,
    ),
    (
        "log_record_count_beyond_bytes",
        Edit::Splice(22, &[0xFF, 0xFF]),
        E::Truncated,
    ),
    ("log_record_op_kind_3", Edit::Set(28, 0xC0), E::BadValue),
    (
        "log_record_op_reserved",
        Edit::Set(28, 0x10),
        E::ReservedBits,
    ),
    (
        "log_record_buttons_reserved",
        Edit::Set(34, 0x1C),
        E::ReservedBits,
    ),
    ("log_records_out_of_order", Edit::Set(35, 100), E::BadOrder),
    ("log_record_tick_at_to", Edit::Set(35, 150), E::BadValue),
    ("log_key_kind_0", Edit::Set(45, 0), E::BadValue),
    ("log_keys_out_of_order", Edit::Set(82, 100), E::BadOrder),
    ("log_hash_tick_at_from", Edit::Set(124, 120), E::BadValue),
    ("log_truncated", Edit::DropLast, E::Truncated),
    ("log_trailing_byte", Edit::Append, E::TrailingBytes),
];

/// Add the `MatchLog` cases.
pub(crate) fn add(c: &mut Cases) {
    c.server("match_log_first_chunk", &ServerMsg::MatchLog(FIRST));
    c.server(
        "match_log_later_chunk",
        &ServerMsg::MatchLog(MatchLog {
            config: None,
            records: List::from_slice(&RECORDS[2..]),
            keys: List::from_slice(&KEYS[1..]),
            ..FIRST
        }),
    );
    c.server(
        "match_log_empty_stretch",
        &ServerMsg::MatchLog(MatchLog {
            from: 7,
            to: 7,
            config: None,
            records: List::from_slice(&[]),
            keys: List::from_slice(&[]),
            hashes: List::from_slice(&[]),
        }),
    );
    let base = match ServerMsg::MatchLog(FIRST).encode_vec() {
        Ok(b) => b,
        Err(e) => return c.problems.push(format!("match log: encode: {e}")),
    };
    for (name, edit, err) in MALFORMED {
        let mut b = base.clone();
        match edit {
            Edit::Set(i, v) => {
                if let Some(x) = b.get_mut(i) {
                    *x = v;
                }
            }
            Edit::Splice(i, s) => {
                if let Some(x) = b.get_mut(i..i + s.len()) {
                    x.copy_from_slice(s);
                }
            }
            Edit::DropLast => {
                b.pop();
            }
            Edit::Append => b.push(0),
        }
        c.bad(name, Dir::Server, b, err);
    }
}
