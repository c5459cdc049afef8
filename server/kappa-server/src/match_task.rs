//! The match task: the tokio loop around a [`Game`]. It owns the clock and the I/O the game
//! has none of: it receives [`Command`]s, answers joins, steps the game on an exact 60 Hz
//! schedule (counting and logging late ticks, timing each tick), publishes the lobby counts
//! after every change, and hands the replay's bytes to its writer as they are made (a frame a
//! second, appended and synced off this task: [`ReplaySink`]); at the end it closes the file
//! and lists it.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use kappa_proto::consts::{KICK_MATCH_ENDED, KICK_SHUTTING_DOWN};
use kappa_sim::config::TICKS_PER_SECOND;
use tokio::sync::mpsc;
use tokio::time::Instant;
use tracing::{info, warn};

use crate::command::{Command, JoinRequest};
use crate::game::{Ending, Game, MatchSettings, Occupancy};
use crate::metrics::Metrics;
use crate::replays::{PlayerResult, ReplayIndex, ReplayMeta, ReplaySink, Status, rfc3339};

/// At most one overrun warning per match per this long.
const OVERRUN_LOG_EVERY: Duration = Duration::from_secs(10);

/// Runs the match until it ends (empty timeout or shutdown), appending its replay to
/// `<data_dir>/<id>.kreplay` as it runs (registered in `replays` as being written), then
/// closes and lists the file. Returns the replay's path, the final tick and the state hash
/// there (what `kappa-sim replay` of that file prints); `None` when the file could not be
/// completed (it is then listed as whatever it holds: interrupted).
pub async fn run(
    settings: MatchSettings,
    mut rx: mpsc::Receiver<Command>,
    occupancy: Arc<Mutex<Occupancy>>,
    metrics: Metrics,
    replays: Arc<ReplayIndex>,
) -> Option<(PathBuf, u64, u64)> {
    let mut game = Game::new(settings, metrics.clone(), Instant::now().into_std());
    let mut sink = ReplaySink::open(&replays, &game.settings().id, metrics.clone());
    sink.append(game.take_replay_bytes());
    let s = game.settings();
    info!(match_id = %s.id, surface = %s.config.surface, bots = s.bots, "match started");
    let start = Instant::now();
    let mut overruns = 0u64;
    let mut last_overrun_log: Option<Instant> = None;
    let mut last_hash = (0, game.state_hash());
    let end_code = loop {
        let next = game.tick() + 1;
        let deadline = start + tick_offset(next);
        tokio::select! {
            biased;
            cmd = rx.recv() => match cmd {
                Some(Command::Shutdown) | None => break KICK_SHUTTING_DOWN,
                Some(cmd) => handle(&mut game, cmd, &occupancy),
            },
            () = tokio::time::sleep_until(deadline) => {
                let late = Instant::now().saturating_duration_since(deadline);
                if late > tick_offset(1) {
                    metrics.tick_overruns.inc();
                    overruns += 1;
                    // One line per burst, not per late tick: a stall is followed by catch-up
                    // ticks that are all late.
                    if last_overrun_log.is_none_or(|t: Instant| t.elapsed() >= OVERRUN_LOG_EVERY) {
                        last_overrun_log = Some(Instant::now());
                        warn!(match_id = %game.settings().id, tick = next, late_ms = late.as_secs_f64() * 1e3,
                              overruns, "tick started more than a period late");
                    }
                }
                let t0 = std::time::Instant::now();
                let cpu0 = crate::metrics::thread_cpu_seconds();
                if let Some(h) = game.step(Instant::now().into_std()) {
                    last_hash = h;
                }
                sink.append(game.take_replay_bytes());
                publish(&occupancy, &game);
                let cpu = cpu0.zip(crate::metrics::thread_cpu_seconds()).map(|(a, b)| (b - a).max(0.0));
                metrics.observe_tick(t0.elapsed().as_secs_f64(), cpu);
                if game.expired(Instant::now().into_std()) {
                    break KICK_MATCH_ENDED;
                }
            }
        }
    };
    let id = game.settings().id.clone();
    let s = game.settings();
    let (surface, pvp) = (s.config.surface, s.config.pvp);
    let ending = game.finish(end_code);
    let Ending {
        path,
        replay,
        tick,
        hash,
        players,
        rounds,
    } = ending;
    let written = sink.finish(replay).await;
    let meta = written.as_ref().ok().map(|&size| {
        let ended_at = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        ReplayMeta {
            id: id.clone(),
            surface: surface.to_string(),
            pvp,
            status: Status::Complete,
            players: players
                .into_iter()
                .map(|(name, score)| PlayerResult {
                    name,
                    score: Some(score),
                })
                .collect(),
            ticks: tick,
            duration_s: tick as f64 / f64::from(TICKS_PER_SECOND),
            rounds: Some(rounds),
            hash: format!("{hash:016x}"),
            size,
            ended_at,
            date: rfc3339(ended_at),
        }
    });
    let listed = meta.is_some();
    let index = replays.clone();
    let list_id = id.clone();
    // The sidecar and retention touch the disk: on the blocking pool.
    if let Err(e) = tokio::task::spawn_blocking(move || index.end(&list_id, meta)).await {
        warn!(match_id = %id, error = %e, "replay not listed");
    }
    match written {
        Ok(size) if listed => {
            metrics.replays_written.inc();
            info!(match_id = %id, path = %path.display(), ticks = tick, bytes = size,
                  hash = format!("{hash:016x}"), last_snapshot_hash = format!("{:016x}", last_hash.1),
                  last_snapshot_hash_tick = last_hash.0, "match ended, replay written");
            Some((path, tick, hash))
        }
        Ok(_) => None,
        Err(e) => {
            warn!(match_id = %id, path = %path.display(), error = %e,
                  "match ended, replay not completed (listed as interrupted if it has frames)");
            None
        }
    }
}

/// Hand one command to the game; answer a join; publish the counts after a join or leave.
fn handle(game: &mut Game, cmd: Command, occupancy: &Mutex<Occupancy>) {
    match cmd {
        Command::Join(JoinRequest {
            conn,
            role,
            name,
            token,
            link,
            reply,
        }) => {
            let answer = game.join(conn, role, &name, token, link);
            if answer.is_ok() {
                publish(occupancy, game);
            }
            // The session may have gone meanwhile; then its Leave follows.
            let _ = reply.send(answer);
        }
        Command::Input {
            conn,
            tick,
            buttons,
        } => game.input(conn, tick, &buttons),
        Command::Leave { conn } => {
            game.leave(Instant::now().into_std(), conn);
            publish(occupancy, game);
        }
        Command::Shutdown => {}
    }
}

/// Publish the game's lobby counts.
fn publish(occupancy: &Mutex<Occupancy>, game: &Game) {
    let now = game.occupancy();
    // Never poisoned: writers only store a few integers and an `Arc` (the game built the
    // leaderboard before, outside the lock).
    *occupancy.lock().unwrap_or_else(|e| e.into_inner()) = now;
}

/// The offset of tick `n` from the match start: exact integer nanoseconds, so that the schedule
/// never drifts (`n · 10⁹ / 60`).
fn tick_offset(n: u64) -> Duration {
    let nanos = u128::from(n) * 1_000_000_000 / u128::from(TICKS_PER_SECOND);
    Duration::from_nanos(u64::try_from(nanos).unwrap_or(u64::MAX))
}

#[cfg(test)]
mod tests {
    //! The loop with paused time: tokio's clock jumps to the next tick's deadline whenever
    //! every task waits, so minutes of a match take a fraction of a second, and every instant
    //! the loop passes the game is exact.

    use futures_util::FutureExt;
    use kappa_geom::SurfaceKind;
    use kappa_proto::consts::{ERR_BAD_TOKEN, REJOIN_GRACE_SECONDS};
    use kappa_proto::msg::{Role, ServerMsg, Token};
    use kappa_sim::{MatchConfig, Replay};
    use tokio::sync::oneshot;

    use super::*;
    use crate::command::{Joined, Refusal};
    use crate::mailbox::{ClientLink, Closer, Outbox, Pending};

    /// A fresh data directory for one test.
    fn data_dir(test: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("kappa-match-task-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    fn settings(dir: &std::path::Path, empty_timeout: Duration) -> MatchSettings {
        MatchSettings {
            id: "loop".into(),
            config: MatchConfig::new(SurfaceKind::Torus),
            max_players: 2,
            snapshot_rate: 30,
            empty_timeout,
            data_dir: dir.to_owned(),
            seed: 11,
            bots: 0,
            spectator_delay_seconds: 0,
        }
    }

    fn index(dir: &std::path::Path) -> Arc<ReplayIndex> {
        Arc::new(ReplayIndex::open(dir, crate::replays::Retention::default()))
    }

    fn metrics() -> Metrics {
        Metrics::register(&mut prometheus_client::registry::Registry::default())
    }

    /// Join through the command queue, as a session does; the link and the answer.
    async fn join(
        tx: &mpsc::Sender<Command>,
        conn: u64,
        token: Option<Token>,
    ) -> (ClientLink, Result<Joined, Refusal>) {
        let link = ClientLink {
            outbox: Arc::new(Outbox::new(1)),
            closer: Closer::default(),
        };
        let (reply, answer) = oneshot::channel();
        let request = JoinRequest {
            conn,
            role: Role::Player,
            name: "ann".into(),
            token,
            link: link.clone(),
            reply,
        };
        tx.send(Command::Join(request))
            .await
            .expect("the match runs");
        (link, answer.await.expect("the match answers"))
    }

    fn token(answer: Result<Joined, Refusal>) -> Token {
        let joined = answer.expect("join accepted");
        match ServerMsg::decode(&joined.welcome).expect("welcome decodes") {
            ServerMsg::Welcome(w) => w.token,
            other => panic!("expected a Welcome, got {other:?}"),
        }
    }

    fn players(occupancy: &Mutex<Occupancy>) -> u32 {
        occupancy.lock().expect("not poisoned").players
    }

    /// The replay file at `path` replays to `(tick, hash)`.
    fn replays_to(path: &std::path::Path, tick: u64, hash: u64) {
        let bytes = std::fs::read(path).expect("the replay was written");
        let world = Replay::from_bytes(&bytes)
            .expect("the replay decodes")
            .play()
            .expect("the replay plays");
        assert_eq!((world.tick(), world.state_hash()), (tick, hash));
    }

    #[tokio::test(start_paused = true)]
    async fn an_empty_match_ends_on_its_timeout_tick_and_writes_its_replay() {
        let dir = data_dir("empty");
        let (_tx, rx) = mpsc::channel(16);
        let occupancy = Arc::new(Mutex::new(Occupancy::default()));
        let m = metrics();
        let ix = index(&dir);
        let ended = run(
            settings(&dir, Duration::from_secs(1)),
            rx,
            occupancy.clone(),
            m.clone(),
            ix.clone(),
        )
        .await;
        let (path, tick, hash) = ended.expect("a replay");
        // Tick 60 is due exactly 1 s after the start: the timeout is seen on that tick.
        assert_eq!(tick, 60);
        assert_eq!(occupancy.lock().expect("not poisoned").tick, 60);
        assert_eq!(m.replays_written.get(), 1);
        assert_eq!(m.tick_overruns.get(), 0, "paused time is never late");
        assert_eq!(path, dir.join("loop.kreplay"));
        replays_to(&path, tick, hash);
        let listed = ix.page(0, 10).0;
        assert_eq!(listed.len(), 1);
        assert_eq!((listed[0].ticks, listed[0].status), (60, Status::Complete));
        assert_eq!(listed[0].hash, format!("{hash:016x}"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[tokio::test(start_paused = true)]
    async fn a_player_rejoins_within_the_grace_and_shutdown_kicks_it() {
        let dir = data_dir("grace");
        let (tx, rx) = mpsc::channel(16);
        let occupancy = Arc::new(Mutex::new(Occupancy::default()));
        let task = tokio::spawn(run(
            settings(&dir, Duration::from_secs(600)),
            rx,
            occupancy.clone(),
            metrics(),
            index(&dir),
        ));
        let grace = Duration::from_secs(u64::from(REJOIN_GRACE_SECONDS));
        let (_, a) = join(&tx, 1, None).await;
        let token = token(a);
        assert_eq!(players(&occupancy), 1, "published on the join");
        tx.send(Command::Leave { conn: 1 })
            .await
            .expect("the match runs");
        tokio::time::sleep(grace - Duration::from_secs(1)).await;
        assert_eq!(players(&occupancy), 0, "published on the leave");
        let (_, again) = join(&tx, 2, Some(token)).await;
        assert_eq!(self::token(again), token, "the slot waited");
        tx.send(Command::Leave { conn: 2 })
            .await
            .expect("the match runs");
        tokio::time::sleep(grace + Duration::from_secs(1)).await;
        let (_, late) = join(&tx, 3, Some(token)).await;
        assert_eq!(late.expect_err("the grace is over").code, ERR_BAD_TOKEN);
        let (link, fresh) = join(&tx, 4, None).await;
        assert_ne!(self::token(fresh), token);
        // Its snapshots arrive every interval, on the loop's schedule.
        tokio::time::sleep(Duration::from_millis(100)).await;
        let mut pending = Pending::default();
        link.outbox
            .take(&mut pending)
            .now_or_never()
            .expect("a snapshot waits");
        tx.send(Command::Shutdown).await.expect("the match runs");
        let (path, tick, hash) = task.await.expect("the task ends").expect("a replay");
        let secs = (2 * REJOIN_GRACE_SECONDS) as u64;
        assert!(
            (secs * 60..=secs * 60 + 7).contains(&tick),
            "stopped after {secs} s and 100 ms of ticks, at {tick}"
        );
        let kick = link.closer.take_last().expect("a last message");
        assert!(matches!(
            ServerMsg::decode(&kick),
            Ok(ServerMsg::Kick {
                code: kappa_proto::consts::KICK_SHUTTING_DOWN,
                ..
            })
        ));
        replays_to(&path, tick, hash);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
