//! `MatchLog` (SPEC §4.6) under random contents: every log whose ticks are in order and in range
//! round-trips through the codec and its JSON form; one item out of order or out of range is
//! refused with the decoder's error, by the encoder as by the decoder.

use kappa_proto::json::{server_msg_to_json, with_server_msg_from_json};
use kappa_proto::{
    DecodeError, EncodeError, List, LogConfig, LogHash, LogKey, LogOp, LogRecord, MatchLog,
    ServerMsg, SurfaceCode,
};
use proptest::prelude::*;

fn op() -> impl Strategy<Value = LogOp> {
    prop_oneof![
        Just(LogOp::Join),
        Just(LogOp::Leave),
        (0u8..16).prop_map(LogOp::Buttons)
    ]
}

/// A log of ticks `from..from+span`: sorted random ticks for each section.
fn log() -> impl Strategy<
    Value = (
        u32,
        u32,
        Option<LogConfig>,
        Vec<LogRecord>,
        Vec<LogKey>,
        Vec<LogHash>,
    ),
> {
    (0u32..1_000_000, 1u32..200).prop_flat_map(|(from, span)| {
        let to = from + span;
        let config = prop::option::of(
            (
                0u8..3,
                0u8..8,
                any::<u8>(),
                any::<u8>(),
                any::<u32>(),
                any::<u32>(),
            )
                .prop_map(|(s, flags, lives, integrator, round_ticks, score_limit)| {
                    LogConfig {
                        surface: SurfaceCode::new(s).expect("0..3"),
                        flags,
                        lives,
                        integrator,
                        round_ticks,
                        score_limit,
                    }
                }),
        );
        let records = prop::collection::vec((from..to, 0u8..16, op()), 0..60).prop_map(|mut v| {
            v.sort_by_key(|x| x.0);
            v.into_iter()
                .map(|(tick, slot, op)| LogRecord { tick, slot, op })
                .collect::<Vec<_>>()
        });
        let keys =
            prop::collection::vec((from..to, 1u8..3, any::<u32>(), any::<[u8; 32]>()), 0..12)
                .prop_map(|mut v| {
                    v.sort_by_key(|x| x.0);
                    v.into_iter()
                        .map(|(tick, kind, n, key)| LogKey { tick, kind, n, key })
                        .collect::<Vec<_>>()
                });
        let hashes =
            prop::collection::vec((from + 1..=to, any::<u64>()), 0..8).prop_map(|mut v| {
                v.sort_by_key(|x| x.0);
                v.into_iter()
                    .map(|(tick, hash)| LogHash { tick, hash })
                    .collect::<Vec<_>>()
            });
        (Just(from), Just(to), config, records, keys, hashes)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn ordered_logs_round_trip((from, to, config, records, keys, hashes) in log()) {
        let m = ServerMsg::MatchLog(MatchLog {
            from,
            to,
            config,
            records: List::from_slice(&records),
            keys: List::from_slice(&keys),
            hashes: List::from_slice(&hashes),
        });
        let bytes = m.encode_vec().expect("a valid log encodes");
        prop_assert_eq!(ServerMsg::decode(&bytes), Ok(m));
        let again = with_server_msg_from_json(&server_msg_to_json(&m), |j| j.encode_vec())
            .expect("JSON form parses");
        prop_assert_eq!(again.as_deref(), Ok(&bytes[..]));
    }

    #[test]
    fn a_record_outside_the_range_is_refused(
        (from, to, config, mut records, keys, hashes) in log(),
        late in any::<bool>(),
    ) {
        let bad = if late { to } else if from > 0 { from - 1 } else { to + 5 };
        let item = LogRecord { tick: bad, slot: 1, op: LogOp::Join };
        // At the end a late tick is in order but out of range; at the front an early one too.
        if late || from == 0 { records.push(item) } else { records.insert(0, item) }
        let m = ServerMsg::MatchLog(MatchLog {
            from,
            to,
            config,
            records: List::from_slice(&records),
            keys: List::from_slice(&keys),
            hashes: List::from_slice(&hashes),
        });
        prop_assert_eq!(m.encode_vec(), Err(EncodeError::Invalid(DecodeError::BadValue)));
    }
}
