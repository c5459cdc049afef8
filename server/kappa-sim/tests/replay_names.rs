//! Name records (format version 4): the recorder writes a player's name with their join, a
//! torn file keeps the names of everyone who joined before its last whole frame, bad names are
//! typed errors, and version 3 files (no names) are still read and re-run.

use kappa_geom::SurfaceKind;
use kappa_sim::replay::{
    Action, FORMAT_VERSION, Field, HEADER_BYTES, Inconsistency, MAX_NAME_BYTES, PlayerName,
    Recorder, parse, parse_prefix,
};
use kappa_sim::{MatchConfig, PlayerId, ReplayError, World};
use xxhash_rust::xxh3::xxh3_64;

fn pid(n: u8) -> PlayerId {
    PlayerId::new(n).expect("test ids are < MAX_PLAYERS")
}

/// A recorded match: Ann joins at 0, Bob at 70, Bob leaves at 130 and Cy takes slot 1 at 140,
/// Ann rejoins under another name at 200; 300 ticks, then the end frame.
fn recorded() -> Vec<u8> {
    let mut world = World::new(MatchConfig::new(SurfaceKind::Torus), 11);
    let mut rec = Recorder::start(&world).expect("fresh");
    let mut file = rec.take_bytes();
    for t in 0..300 {
        match t {
            0 => {
                rec.join_named(&mut world, pid(0), "Ann").expect("free");
            }
            70 => {
                rec.join_named(&mut world, pid(1), "Bob").expect("free");
            }
            130 => rec.leave(&mut world, pid(1)).expect("present"),
            140 => {
                rec.join_named(&mut world, pid(1), "Cy").expect("free");
            }
            200 => rec.rename(&world, pid(0), "Ann (2)").expect("present"),
            _ => {}
        }
        rec.step(&mut world, &[]);
        file.extend_from_slice(&rec.take_bytes());
    }
    rec.end(&world);
    file.extend_from_slice(&rec.take_bytes());
    file
}

#[test]
fn names_ride_with_the_joins_and_a_torn_file_keeps_them() {
    let file = recorded();
    let r = parse(&file).expect("a valid replay");
    assert!(r.complete);
    assert_eq!(
        r.names.iter().map(|n| n.name.as_str()).collect::<Vec<_>>(),
        ["Ann", "Bob", "Cy", "Ann (2)"]
    );
    assert_eq!(r.name_at(pid(1), 100), Some("Bob"));
    assert_eq!(
        r.name_at(pid(1), 135),
        Some("Bob"),
        "the slot's last player"
    );
    assert_eq!(r.name_at(pid(1), 299), Some("Cy"));
    assert_eq!(r.name_at(pid(0), 150), Some("Ann"));
    assert_eq!(r.name_at(pid(0), 250), Some("Ann (2)"));
    assert_eq!(
        r.roster(),
        vec![(pid(0), Some("Ann (2)")), (pid(1), Some("Cy"))]
    );
    r.play().expect("names do not touch the re-run");
    // Cut inside the frame of ticks 120–180 (a crash): the frames before it are whole.
    let end120 = (HEADER_BYTES..file.len())
        .find(|&n| parse_prefix(&file[..n]).is_ok_and(|(r, _)| r.ticks == 120))
        .expect("a frame ends at tick 120");
    let (t, covered) = parse_prefix(&file[..end120 + 9]).expect("a torn file parses");
    assert_eq!((t.ticks, covered, t.complete), (120, end120, false));
    assert_eq!(
        t.roster(),
        vec![(pid(0), Some("Ann")), (pid(1), Some("Bob"))]
    );
    assert_eq!(t.to_bytes(), &file[..covered]);
}

#[test]
fn the_recorder_cleans_names_and_refuses_absent_players() {
    let mut world = World::new(MatchConfig::new(SurfaceKind::Elliptic), 3);
    let mut rec = Recorder::start(&world).expect("fresh");
    rec.join_named(&mut world, pid(4), &format!("x\u{7}{}", "ü".repeat(40)))
        .expect("free");
    rec.join_named(&mut world, pid(5), "\n").expect("free");
    assert!(rec.rename(&world, pid(6), "nobody").is_err());
    let r = rec.finish(&world);
    assert_eq!(r.names.len(), 1, "a name with nothing left is not recorded");
    let name = &r.names[0].name;
    assert!(
        name.len() <= MAX_NAME_BYTES && name.starts_with("xü"),
        "{name:?}"
    );
    assert_eq!(parse(&r.to_bytes()), Ok(r));
}

/// `bytes` with its version set to `v` and the header checksum made right again.
fn as_version(bytes: &[u8], v: u16) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[8..10].copy_from_slice(&v.to_le_bytes());
    let sum = xxh3_64(&b[..HEADER_BYTES - 8]);
    b[HEADER_BYTES - 8..HEADER_BYTES].copy_from_slice(&sum.to_le_bytes());
    b
}

#[test]
fn version_3_files_are_still_read() {
    let v3 = include_bytes!("data/v3-torus.kreplay");
    assert_eq!(u16::from_le_bytes([v3[8], v3[9]]), 3);
    let r = parse(v3).expect("a version 3 file");
    assert!(r.complete && r.names.is_empty());
    assert!(
        r.records
            .iter()
            .any(|x| matches!(x.action, Action::Join(_)))
    );
    assert!(r.roster().iter().all(|(_, n)| n.is_none()));
    // Recorded by the build before version 4 (`kappa-sim run --surface torus --seed 5
    // --ticks 400 --bots 3`), whose last line was this hash.
    let w = r.play().expect("re-runs to its recorded hashes");
    assert_eq!(w.state_hash(), 0xe5ae_d592_ee77_9c0e);
    // Written again, it is a version 4 file with the same content.
    let v4 = r.to_bytes();
    assert_eq!(u16::from_le_bytes([v4[8], v4[9]]), FORMAT_VERSION);
    assert_eq!(&as_version(&v4, 3)[..], &v3[..]);
    assert_eq!(parse(&v4), Ok(r));
    // A name record in a version 3 file is an unknown op.
    let named = as_version(&recorded(), 3);
    assert!(matches!(
        parse(&named),
        Err(ReplayError::BadField {
            field: Field::Op,
            ..
        })
    ));
}

/// One sealed frame after a valid header: a check frame at tick 1 holding `records`.
fn one_frame(records: &[u8], count: u8) -> Vec<u8> {
    let mut b = recorded()[..HEADER_BYTES].to_vec();
    let mut body = vec![1u8, 1];
    body.extend_from_slice(&[0; 8]);
    body.push(count);
    body.extend_from_slice(records);
    let mut f = (body.len() as u32).to_le_bytes().to_vec();
    f.extend_from_slice(&body);
    let sum = xxh3_64(&f);
    f.extend_from_slice(&sum.to_le_bytes());
    b.extend_from_slice(&f);
    b
}

#[test]
fn bad_names_are_typed_errors() {
    let join = [0u8, 0x02];
    let name = |bytes: &[u8]| {
        let mut r = join.to_vec();
        r.extend_from_slice(&[0, 0xc2, bytes.len() as u8]);
        r.extend_from_slice(bytes);
        r
    };
    let ok = one_frame(&name(b"Ann"), 2);
    let r = parse(&ok).expect("a join and its name");
    assert_eq!(
        r.names,
        vec![PlayerName {
            tick: 0,
            at: 1,
            player: pid(2),
            name: "Ann".into()
        }]
    );
    let name_at = HEADER_BYTES + 4 + 11 + 2;
    for bad in [
        &b""[..],
        b"\xff\xfe",
        b"a\x1bb",
        &[b'a'; MAX_NAME_BYTES + 1],
    ] {
        assert_eq!(
            parse(&one_frame(&name(bad), 2)),
            Err(ReplayError::BadField {
                offset: name_at + 2,
                field: Field::Name
            }),
            "{bad:?}"
        );
    }
    // The name of a player not in the match.
    assert_eq!(
        parse(&one_frame(&[0, 0xc3, 1, b'x'], 1)),
        Err(ReplayError::Inconsistent {
            offset: HEADER_BYTES + 4 + 11,
            index: 0,
            what: Inconsistency::AbsentPlayer
        })
    );
    // A length past the frame's content.
    assert!(matches!(
        parse(&one_frame(&[0, 0x02, 0, 0xc2, 9, b'x'], 2)),
        Err(ReplayError::BadField {
            field: Field::FrameLength,
            ..
        })
    ));
}
