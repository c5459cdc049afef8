//! The `kappa-sim` binary: run → record → replay prints the same last line; bad arguments and
//! bad files give a message and a non-zero exit, never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

use kappa_sim::replay::HEADER_BYTES;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kappa-sim"))
}

fn last_line(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .unwrap_or_default()
        .to_owned()
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("kappa-sim-cli-{}-{name}", std::process::id()))
}

#[track_caller]
fn assert_clean_failure(o: &Output, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{what}: exit 0");
    assert!(!err.contains("panicked"), "{what}: panicked: {err}");
    assert!(!err.trim().is_empty(), "{what}: no message");
}

#[test]
fn run_record_replay_same_hash() {
    for surface in ["torus", "elliptic", "genus2"] {
        let file = tmp(&format!("{surface}.ksr"));
        let run = bin()
            .args([
                "run",
                "--surface",
                surface,
                "--seed",
                "42",
                "--ticks",
                "300",
                "--bots",
                "3",
            ])
            .arg("--record")
            .arg(&file)
            .output()
            .expect("the binary runs");
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let line = last_line(&run);
        assert!(
            line.starts_with("hash ") && line.len() == 21,
            "last line {line:?}"
        );
        let replay = bin()
            .arg("replay")
            .arg(&file)
            .output()
            .expect("the binary runs");
        assert!(
            replay.status.success(),
            "{}",
            String::from_utf8_lossy(&replay.stderr)
        );
        assert_eq!(last_line(&replay), line, "{surface}");
        let again = bin()
            .args([
                "run",
                "--surface",
                surface,
                "--seed",
                "42",
                "--ticks",
                "300",
                "--bots",
                "3",
            ])
            .output()
            .expect("the binary runs");
        assert_eq!(last_line(&again), line, "{surface}: not deterministic");
        let _ = std::fs::remove_file(&file);
    }
}

/// A PvP bot match of one life each goes through rounds: the summary says how many ended, and
/// the replay prints the very same summary (round state and every player's round stats).
#[test]
fn run_prints_the_rounds_and_replay_agrees() {
    let file = tmp("rounds.ksr");
    let run = bin()
        .args([
            "run",
            "--surface",
            "torus",
            "--seed",
            "7",
            "--ticks",
            "3000",
            "--bots",
            "4",
            "--pvp",
            "--lives",
            "1",
            "--round-ticks",
            "600",
        ])
        .arg("--record")
        .arg(&file)
        .output()
        .expect("the binary runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = String::from_utf8_lossy(&run.stdout).into_owned();
    let ended: u32 = out
        .lines()
        .find_map(|l| l.strip_prefix("rounds ended "))
        .and_then(|rest| rest.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("a `rounds ended N …` line");
    assert!(ended >= 3, "{out}");
    assert_eq!(out.lines().filter(|l| l.contains(" kills ")).count(), 4);
    for i in 1..=4 {
        let name = format!(" name \"bot {i}\"");
        assert_eq!(
            out.lines().filter(|l| l.ends_with(&name)).count(),
            1,
            "bot {i}'s line ends with its recorded name: {out}"
        );
    }
    // The replay prints the same, names included: they come from the file.
    let replay = bin()
        .arg("replay")
        .arg(&file)
        .output()
        .expect("the binary runs");
    assert_eq!(String::from_utf8_lossy(&replay.stdout), out);
    let _ = std::fs::remove_file(&file);
}

#[test]
fn bad_arguments_fail_cleanly() {
    for args in [
        vec![
            "run",
            "--surface",
            "sphere",
            "--seed",
            "1",
            "--ticks",
            "1",
            "--bots",
            "1",
        ],
        vec![
            "run",
            "--surface",
            "torus",
            "--seed",
            "-1",
            "--ticks",
            "1",
            "--bots",
            "1",
        ],
        vec![
            "run",
            "--surface",
            "torus",
            "--seed",
            "1",
            "--ticks",
            "x",
            "--bots",
            "1",
        ],
        vec![
            "run",
            "--surface",
            "torus",
            "--seed",
            "1",
            "--ticks",
            "1",
            "--bots",
            "99",
        ],
        vec!["run", "--surface", "torus", "--seed", "1", "--ticks", "1"],
        vec![
            "run",
            "--surface",
            "torus",
            "--seed",
            "1",
            "--ticks",
            "1",
            "--bots",
            "1",
            "--lives",
            "0",
        ],
        vec!["fly"],
        vec![],
    ] {
        let o = bin().args(&args).output().expect("the binary runs");
        assert_clean_failure(&o, &format!("{args:?}"));
    }
}

#[test]
fn bad_files_fail_cleanly() {
    let good = tmp("good.ksr");
    let run = bin()
        .args([
            "run",
            "--surface",
            "genus2",
            "--seed",
            "1",
            "--ticks",
            "120",
            "--bots",
            "2",
        ])
        .arg("--record")
        .arg(&good)
        .output()
        .expect("the binary runs");
    assert!(run.status.success());
    let bytes = std::fs::read(&good).expect("recorded");
    // The seed (the header's checksum fails) and the first frame (a checksum fails with
    // frames after it): corrupt, not a torn last write.
    let mut corrupt_header = bytes.clone();
    corrupt_header[15] ^= 0x55;
    let mut corrupt_frame = bytes.clone();
    corrupt_frame[HEADER_BYTES + 6] ^= 0x55;
    let cases: Vec<(&str, Vec<u8>)> = vec![
        (
            "truncated in the header",
            bytes[..HEADER_BYTES - 1].to_vec(),
        ),
        ("corrupt header", corrupt_header),
        ("corrupt frame", corrupt_frame),
        ("foreign", b"#!/bin/sh\necho hello\n".to_vec()),
        ("empty", Vec::new()),
    ];
    for (name, data) in cases {
        let f = tmp(name);
        std::fs::write(&f, data).expect("temp dir is writable");
        let o = bin()
            .arg("replay")
            .arg(&f)
            .output()
            .expect("the binary runs");
        assert_clean_failure(&o, name);
        let _ = std::fs::remove_file(&f);
    }
    let o = bin()
        .arg("replay")
        .arg(tmp("missing"))
        .output()
        .expect("runs");
    assert_clean_failure(&o, "missing file");
    let _ = std::fs::remove_file(&good);
}

/// A file cut in the middle (a crash's) re-runs up to its last complete frame, checks the
/// hashes it has, and says "interrupted" on stderr.
#[test]
fn an_interrupted_file_replays_to_its_last_frame() {
    let good = tmp("whole.ksr");
    let run = bin()
        .args([
            "run",
            "--surface",
            "torus",
            "--seed",
            "3",
            "--ticks",
            "200",
            "--bots",
            "2",
        ])
        .arg("--record")
        .arg(&good)
        .output()
        .expect("the binary runs");
    assert!(run.status.success());
    let bytes = std::fs::read(&good).expect("recorded");
    let cut = tmp("cut.ksr");
    std::fs::write(&cut, &bytes[..bytes.len() - 5]).expect("temp dir is writable");
    let o = bin().arg("replay").arg(&cut).output().expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    // 200 ticks: check frames at 60, 120 and 180; the torn end frame is left out.
    assert!(
        err.contains("interrupted replay, 180 ticks, 3 state hashes verified"),
        "{err}"
    );
    assert!(last_line(&o).starts_with("hash "));
    let _ = std::fs::remove_file(&good);
    let _ = std::fs::remove_file(&cut);
}
