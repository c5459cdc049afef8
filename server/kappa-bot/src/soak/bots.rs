//! The bots of a run: connect them all (spread over `--connect-every`), run each to its end,
//! collect their outcomes after the shutdown, and sum them up — the disconnects that were not
//! asked for, and the totals and problems the bots noticed.

use kappa_proto::consts::KICK_SHUTTING_DOWN;
use kappa_proto::msg::Role;
use tokio::task::JoinSet;
use tokio::time::{Duration, Instant};
use tokio_util::sync::CancellationToken;
use tracing::{info, warn};

use super::SoakArgs;
use super::server::{Created, rss};
use crate::client::{Bot, BotConfig, BotStats, End};
use crate::process::ServerProcess;
use crate::report::BotTotals;

/// One bot's outcome.
#[derive(Debug)]
pub(super) struct Outcome {
    pub(super) match_index: usize,
    pub(super) name: String,
    pub(super) role: Role,
    pub(super) connect_error: Option<String>,
    pub(super) end: Option<End>,
    pub(super) ended_at: Option<Instant>,
    pub(super) stats: BotStats,
    pub(super) hashes: Vec<(u64, u64)>,
    pub(super) score: u64,
}

async fn bot_task(
    match_index: usize,
    config: BotConfig,
    until: Instant,
    stop: CancellationToken,
) -> Outcome {
    let name = config.name.clone();
    let role = config.role;
    match Bot::connect(config).await {
        Err(e) => Outcome {
            match_index,
            name,
            role,
            connect_error: Some(e.to_string()),
            end: None,
            ended_at: None,
            stats: BotStats::default(),
            hashes: Vec::new(),
            score: 0,
        },
        Ok(mut bot) => {
            let end = bot.run(until, &stop).await;
            let ended_at = bot.ended.as_ref().map(|(_, at)| *at);
            let score = bot.my_record().map_or(0, |r| u64::from(r.score));
            Outcome {
                match_index,
                name,
                role,
                connect_error: None,
                end: Some(end),
                ended_at,
                stats: std::mem::take(&mut bot.stats),
                hashes: std::mem::take(&mut bot.hashes),
                score,
            }
        }
    }
}

/// The bots, connecting.
pub(super) struct Fleet {
    /// One task per bot.
    pub(super) tasks: JoinSet<Outcome>,
    /// Bots started.
    pub(super) n: u32,
    /// The server's RSS once the first bot connected.
    pub(super) first_sample: Option<u64>,
}

/// Start the player bots of every match, then the spectators (spread over the matches), one
/// each `--connect-every`; each stops at `bots_until` or on `stop`.
pub(super) async fn spawn_all(
    args: &SoakArgs,
    base: &str,
    matches: &[Created],
    child: Option<&ServerProcess>,
    bots_until: Instant,
    stop: &CancellationToken,
) -> Fleet {
    let mut tasks = JoinSet::new();
    let mut first_sample = None;
    let mut count = 0u32;
    let mut spawn = |tasks: &mut JoinSet<Outcome>, mi: usize, role, name: String| {
        let mut cfg =
            BotConfig::new(base, &matches[mi].id, role, &name).over(args.transport.of(count));
        count += 1;
        cfg.lead_ticks = args.lead_ticks;
        cfg.stall_after = args.stall_after;
        cfg.jump_bound = args.jump_bound;
        tasks.spawn(bot_task(mi, cfg, bots_until, stop.clone()));
    };
    let mut n = 0u32;
    for mi in 0..matches.len() {
        for b in 0..args.bots_per_match {
            spawn(&mut tasks, mi, Role::Player, format!("p{mi}-{b}"));
            n += 1;
            tokio::time::sleep(args.connect_every).await;
            if first_sample.is_none() {
                first_sample = rss(child);
            }
        }
    }
    for s in 0..args.spectators as usize {
        let mi = s % matches.len();
        spawn(&mut tasks, mi, Role::Spectator, format!("s{mi}-{s}"));
        n += 1;
        tokio::time::sleep(args.connect_every).await;
    }
    info!(bots = n, "bots started");
    Fleet {
        tasks,
        n,
        first_sample,
    }
}

/// Let the bots read their kick, then stop the rest; every outcome that arrives in time.
pub(super) async fn collect(mut tasks: JoinSet<Outcome>, stop: &CancellationToken) -> Vec<Outcome> {
    tokio::time::sleep(Duration::from_millis(300)).await;
    stop.cancel();
    let mut outcomes = Vec::new();
    let collect = async {
        while let Some(r) = tasks.join_next().await {
            if let Ok(o) = r {
                outcomes.push(o);
            }
        }
    };
    if tokio::time::timeout(Duration::from_secs(20), collect)
        .await
        .is_err()
    {
        warn!("some bots did not stop in time");
    }
    tasks.abort_all();
    outcomes
}

/// Disconnects: anything but our own stop, the deadline, or the kick after our SIGTERM (a
/// close without that kick means the drain lost it), plus the bots (of `n`) whose outcome was
/// lost. Their count and a few examples.
pub(super) fn disconnects(
    outcomes: &[Outcome],
    n: u32,
    child_server: bool,
    sigterm_at: Instant,
) -> (u64, Vec<String>) {
    let mut disconnects = 0u64;
    let mut disconnect_examples = Vec::new();
    for o in outcomes {
        let why = if let Some(e) = &o.connect_error {
            Some(format!("connect: {e}"))
        } else {
            match &o.end {
                Some(End::Stopped | End::Deadline) | None => None,
                Some(End::Kicked { code, .. })
                    if *code == KICK_SHUTTING_DOWN
                        && child_server
                        && o.ended_at.is_some_and(|t| t >= sigterm_at) =>
                {
                    None
                }
                Some(other) => Some(format!("{other:?}")),
            }
        };
        if let Some(why) = why {
            disconnects += 1;
            if disconnect_examples.len() < 8 {
                disconnect_examples.push(format!("{} ({:?}): {why}", o.name, o.role));
            }
        }
    }
    let lost = u64::from(n).saturating_sub(outcomes.len() as u64);
    disconnects += lost;
    (disconnects, disconnect_examples)
}

/// Totals over the bots, and what they noticed.
pub(super) struct Totals {
    /// The report's totals.
    pub(super) bots: BotTotals,
    /// Snapshots that did not decode or apply (CRC mismatches included).
    pub(super) snapshot_errors: u64,
    /// Stalled streams.
    pub(super) stalls: u64,
    /// Entity jumps.
    pub(super) jumps: u64,
    /// The largest jump, units.
    pub(super) max_jump: f64,
    /// Bytes received.
    pub(super) bytes_in: u64,
}

/// Sum the outcomes up (and log the first problem each bot noticed).
pub(super) fn totals(outcomes: &[Outcome]) -> Totals {
    let mut bots = BotTotals {
        sessions: outcomes.len() as u64,
        ..BotTotals::default()
    };
    let (mut snapshot_errors, mut stalls, mut jumps, mut max_jump, mut bytes_in) =
        (0u64, 0u64, 0u64, 0f64, 0u64);
    for o in outcomes {
        let s = &o.stats;
        bots.tables += s.tables;
        bots.keyframes += s.keyframes;
        bots.keyframe_requests += s.keyframe_requests;
        bots.input_messages += s.input_messages;
        bots.input_ticks += s.input_ticks;
        bots.fire_ticks += s.fire_ticks;
        bots.max_rtt_ms = bots.max_rtt_ms.max(s.max_rtt_ms);
        bots.longest_gap_ms = bots.longest_gap_ms.max(s.longest_gap_ms);
        bots.total_score += o.score;
        bots.rounds_ended_seen += s.rounds_ended;
        snapshot_errors += s.decode_errors + s.apply_errors + s.crc_mismatches;
        stalls += s.stalls;
        jumps += s.jumps;
        max_jump = max_jump.max(s.max_jump);
        bytes_in += s.bytes_in;
        if let Some(e) = &s.first_error {
            warn!(bot = %o.name, error = %e, "bot noticed");
        }
    }
    Totals {
        bots,
        snapshot_errors,
        stalls,
        jumps,
        max_jump,
        bytes_in,
    }
}
