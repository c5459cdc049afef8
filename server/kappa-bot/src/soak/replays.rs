//! Desyncs: find every match's replay (the child's data directory, or `--replay-dir` after
//! waiting up to `--replay-wait`), re-run them offline on up to two threads, and compare each
//! with the `(tick, hash)` pairs its bots saw, counting the rounds that ended in each re-run.

use std::path::PathBuf;

use anyhow::Context;
use kappa_sim::Replay;
use tokio::time::{Duration, Instant};
use tracing::warn;

use super::SoakArgs;
use super::bots::Outcome;
use super::server::Created;
use crate::process::{ServerProcess, list_replays};
use crate::report::ReplayFigures;
use crate::verify::{SeenHashes, verify};

/// What the replays said.
pub(super) struct Verified {
    /// The hashes each match's bots saw.
    pub(super) seen: Vec<SeenHashes>,
    /// Replays expected, found and re-run.
    pub(super) replays: ReplayFigures,
    /// Hashes that differ from the replay.
    pub(super) desyncs: u64,
    /// Hashes compared.
    pub(super) hashes_checked: u64,
    /// Whether every match's replay was re-run (else the desync count is not a measurement).
    pub(super) verify_ok: bool,
}

/// Re-run every match's replay against what its bots saw.
pub(super) async fn verify_all(
    args: &SoakArgs,
    child: Option<&ServerProcess>,
    matches: &[Created],
    outcomes: &[Outcome],
) -> anyhow::Result<Verified> {
    let replay_dir = match (child, &args.replay_dir) {
        (Some(p), _) => Some(p.data_dir.clone()),
        (None, Some(d)) => Some(d.clone()),
        (None, None) => None,
    };
    let mut seen: Vec<SeenHashes> = vec![SeenHashes::default(); matches.len()];
    for o in outcomes {
        seen[o.match_index].add(&o.hashes);
    }
    let mut replays = ReplayFigures {
        expected: matches.len() as u64,
        ..ReplayFigures::default()
    };
    let mut desyncs = 0u64;
    let mut hashes_checked = 0u64;
    let mut verify_ok = replay_dir.is_some();
    if let Some(dir) = &replay_dir {
        let find = |id: &str| {
            list_replays(dir).into_iter().find(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n == format!("{id}.kreplay"))
            })
        };
        // A server appends to a match's file while it runs: wait for its end frame.
        let complete = |id: &str| {
            find(id)
                .and_then(|p| std::fs::read(p).ok())
                .and_then(|b| Replay::from_bytes(&b).ok())
                .is_some_and(|r| r.complete)
        };
        if child.is_none() {
            let deadline = Instant::now() + args.replay_wait;
            while Instant::now() < deadline && matches.iter().any(|m| !complete(&m.id)) {
                tokio::time::sleep(Duration::from_millis(500)).await;
            }
        }
        let files: Vec<Option<PathBuf>> = matches.iter().map(|m| find(&m.id)).collect();
        // Re-run on up to two threads (the machine has two cores).
        let jobs: Vec<(usize, PathBuf, SeenHashes)> = files
            .iter()
            .enumerate()
            .filter_map(|(i, f)| f.clone().map(|f| (i, f, seen[i].clone())))
            .collect();
        let results = tokio::task::spawn_blocking(move || {
            let (a, b): (Vec<_>, Vec<_>) = jobs.into_iter().partition(|(i, _, _)| i % 2 == 0);
            let run = |jobs: Vec<(usize, PathBuf, SeenHashes)>| {
                jobs.into_iter()
                    .map(|(i, f, s)| {
                        let r = std::fs::read(&f)
                            .ok()
                            .and_then(|b| Replay::from_bytes(&b).ok())
                            .map(|replay| verify(&replay, &s));
                        (i, r)
                    })
                    .collect::<Vec<_>>()
            };
            std::thread::scope(|sc| {
                let h = sc.spawn(|| run(b));
                let mut out = run(a);
                out.extend(h.join().unwrap_or_default());
                out
            })
        })
        .await
        .context("replay verification")?;
        for (i, r) in results {
            match r {
                Some(v) => {
                    replays.verified += 1;
                    replays.ticks += v.ticks;
                    replays.rounds_ended += v.rounds_ended;
                    replays.rounds_ended_min = Some(
                        replays
                            .rounds_ended_min
                            .map_or(v.rounds_ended, |m| m.min(v.rounds_ended)),
                    );
                    replays.hashes_after_round_1 += v.checked_after_round_1;
                    desyncs += v.desyncs;
                    hashes_checked += v.checked;
                    for d in &v.examples {
                        warn!(match_id = %matches[i].id, tick = d.tick, published = format!("{:016x}", d.published),
                              replayed = ?d.replayed.map(|h| format!("{h:016x}")), "desync");
                    }
                }
                None => warn!(match_id = %matches[i].id, "replay unreadable"),
            }
        }
        verify_ok = replays.verified == replays.expected;
    }
    Ok(Verified {
        seen,
        replays,
        desyncs,
        hashes_checked,
        verify_ok,
    })
}
