//! Snapshot parts (SPEC §4.4) and the size figures of the standard match.

use kappa_proto::consts::MAX_SERVER_MESSAGE_BYTES;
use kappa_proto::parts::{encode_snapshot_parts_vec, encode_snapshot_parts_within};
use kappa_proto::samples::{
    SampleTable, delta_header, keyframe_header, standard_delta_ships, standard_keyframe,
};
use kappa_proto::{EncodeError, List, ServerMsg, Snapshot, SnapshotHeader};

/// Decode parts and concatenate their sections; checks the part headers on the way.
fn reassemble(parts: &[Vec<u8>], header: &SnapshotHeader) -> SampleTable {
    let mut t = SampleTable::default();
    for (i, p) in parts.iter().enumerate() {
        let Ok(ServerMsg::Snapshot(s)) = ServerMsg::decode(p) else {
            panic!("part {i} does not decode");
        };
        assert_eq!(usize::from(s.header.part), i);
        assert_eq!(s.header.more_parts, i + 1 < parts.len());
        assert_eq!(s.header.hash, if i == 0 { header.hash } else { None });
        assert_eq!(
            (s.header.tick, s.header.baseline, s.header.table_crc),
            (header.tick, header.baseline, header.table_crc)
        );
        t.ships.extend(s.ships.iter());
        t.rocks.extend(s.rocks.iter());
        t.bullets.extend(s.bullets.iter());
        t.removed.extend(s.removed.iter());
        t.players.extend(s.players.iter());
    }
    t
}

#[test]
fn standard_keyframe_takes_two_parts_that_reassemble() {
    let kf = standard_keyframe();
    let header = keyframe_header(1800, 42);
    let parts = encode_snapshot_parts_vec(&kf.snapshot(header)).unwrap();
    assert_eq!(parts.len(), 2);
    assert!(parts.iter().all(|p| p.len() <= MAX_SERVER_MESSAGE_BYTES));
    assert_eq!(reassemble(&parts, &header), kf);
}

#[test]
fn tiny_parts_split_at_every_item_boundary() {
    let kf = standard_keyframe();
    for max in [60usize, 97, 200, 512] {
        let header = keyframe_header(1800, 42);
        let mut parts = Vec::new();
        let n = encode_snapshot_parts_within(&kf.snapshot(header), max, |p| parts.push(p.to_vec()))
            .unwrap();
        assert_eq!(n, parts.len());
        assert!(parts.iter().all(|p| p.len() <= max), "max {max}");
        assert_eq!(reassemble(&parts, &header), kf, "max {max}");
    }
    // A part too small for one record, and too many parts.
    assert_eq!(
        encode_snapshot_parts_within(&kf.snapshot(keyframe_header(1800, 0)), 30, |_| {}),
        Err(EncodeError::TooLarge)
    );
    let many: Vec<u32> = (0..120_000).map(|i| i * 35_000).collect();
    let s = Snapshot {
        header: delta_header(10, 5, 0),
        removed: List::from_slice(&many),
        ..Snapshot::default()
    };
    let r = encode_snapshot_parts_vec(&s).map(|p| p.len());
    assert_eq!(r, Err(EncodeError::TooManyParts));
}

#[test]
fn a_small_snapshot_is_one_part_equal_to_encode() {
    let delta = standard_delta_ships();
    let s = delta.snapshot(delta_header(1802, 1800, 7));
    let parts = encode_snapshot_parts_vec(&s).unwrap();
    assert_eq!(parts, vec![ServerMsg::Snapshot(s).encode_vec().unwrap()]);
    let empty = encode_snapshot_parts_vec(&Snapshot::default()).unwrap();
    assert_eq!(empty.len(), 1);
}

/// The figures quoted in the report and ARCHITECTURE notes; exact, so a codec change shows.
#[test]
fn standard_match_sizes() {
    let kf = standard_keyframe();
    let header = keyframe_header(1800, 42);
    let parts = encode_snapshot_parts_vec(&kf.snapshot(header)).unwrap();
    let sizes: Vec<usize> = parts.iter().map(Vec::len).collect();
    // The whole keyframe as one (over-long) message: encode into a big buffer via the parts
    // encoder with no limit is impossible, so count header + one bit stream by hand.
    let mut scratch = Vec::new();
    let table = kappa_proto::crc::canonical_table(
        List::from_slice(&kf.ships),
        List::from_slice(&kf.rocks),
        List::from_slice(&kf.bullets),
        &mut scratch,
    )
    .unwrap();
    let delta = standard_delta_ships();
    let d = ServerMsg::Snapshot(delta.snapshot(delta_header(1802, 1800, 7)))
        .encode_vec()
        .unwrap();
    let whole = kappa_proto::parts::snapshot_encoded_len(&kf.snapshot(header)).unwrap();
    let no_players = SampleTable {
        players: vec![],
        ..kf.clone()
    };
    let whole_no_players =
        kappa_proto::parts::snapshot_encoded_len(&no_players.snapshot(header)).unwrap();
    println!(
        "standard keyframe: {whole} bytes as one stream ({whole_no_players} without the 8 player records), parts {sizes:?} = {} bytes; canonical table {table} bytes",
        sizes.iter().sum::<usize>()
    );
    println!("standard delta, 8 ship residuals: {} bytes", d.len());
    assert_eq!(sizes, [1194, 729]);
    assert_eq!(d.len(), 56);
    assert_eq!(
        kappa_proto::parts::snapshot_encoded_len(&delta.snapshot(delta_header(1802, 1800, 7))),
        Ok(56)
    );
    assert_eq!((whole, whole_no_players, table), (1900, 1870, 1843));
}

/// The table CRC of the standard keyframe; the TypeScript suite asserts the same number from the
/// records it decodes out of the golden vector parts.
#[test]
fn standard_keyframe_table_crc() {
    let kf = standard_keyframe();
    let mut scratch = Vec::new();
    let crc = kappa_proto::table_crc(
        List::from_slice(&kf.ships),
        List::from_slice(&kf.rocks),
        List::from_slice(&kf.bullets),
        &mut scratch,
    )
    .unwrap();
    println!("standard keyframe table CRC: {crc:#010x}");
    assert_eq!(crc, STANDARD_KEYFRAME_TABLE_CRC);
}

const STANDARD_KEYFRAME_TABLE_CRC: u32 = 0x8539_9B8C;
