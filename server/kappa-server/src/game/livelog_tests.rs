//! The spectators' input log on a [`Game`] alone: players never get it, every spectator's chunks
//! join up from tick 0 (a late one catches up), and a world given only the log — inputs and the
//! keys revealed at their ticks, never the seed — re-simulates the match to the server's hashes.

use std::sync::Arc;
use std::time::{Duration, Instant};

use futures_util::FutureExt;
use kappa_geom::SurfaceKind;
use kappa_proto::consts::SPECTATOR_BATCH;
use kappa_proto::msg::{Role, ServerMsg};
use kappa_proto::{LogHash, LogKey, LogOp, LogRecord};
use kappa_sim::{Buttons, Input, Integrator, KeyId, KeyKind, MatchConfig, PlayerId, World};

use super::{Game, MatchSettings};
use crate::mailbox::{ClientLink, Closer, Outbox, Pending};
use crate::metrics::Metrics;

pub(super) fn link(role: Role) -> ClientLink {
    let batch = if role == Role::Player {
        1
    } else {
        SPECTATOR_BATCH
    };
    ClientLink {
        outbox: Arc::new(Outbox::new(batch)),
        closer: Closer::default(),
    }
}

/// What one client has received of the log.
#[derive(Default)]
pub(super) struct Received {
    pub(super) chunks: usize,
    pub(super) config: Option<kappa_proto::LogConfig>,
    pub(super) to: u32,
    pub(super) records: Vec<LogRecord>,
    pub(super) keys: Vec<LogKey>,
    pub(super) hashes: Vec<LogHash>,
}

/// Drain what the writer could take now, appending the MatchLog chunks (which must join up).
pub(super) fn drain(l: &ClientLink, r: &mut Received) {
    let mut p = Pending::default();
    if l.outbox.take(&mut p).now_or_never().is_none() {
        return;
    }
    absorb(&p.control, r);
}

/// Append the MatchLog chunks among `control` (which must join up) to `r`.
pub(super) fn absorb<'a>(control: impl IntoIterator<Item = &'a bytes::Bytes>, r: &mut Received) {
    for m in control {
        if let ServerMsg::MatchLog(m) = ServerMsg::decode(m).expect("server messages decode") {
            assert_eq!(m.from, r.to, "chunks join up");
            assert_eq!(
                m.config.is_some(),
                r.chunks == 0,
                "the config comes first, once"
            );
            r.config = r.config.or(m.config);
            r.chunks += 1;
            r.to = m.to;
            r.records.extend(m.records.iter());
            r.keys.extend(m.keys.iter());
            r.hashes.extend(m.hashes.iter());
        }
    }
}

/// Re-run the received log in a revealed-key world, revealing each key only before its tick.
/// Returns how many hashes were checked.
pub(super) fn resimulate(config: MatchConfig, r: &Received) -> usize {
    let c = r.config.expect("the log has its config");
    let surface = SurfaceKind::from_code(c.surface.get()).expect("a surface code");
    let config_back = MatchConfig {
        surface,
        pvp: c.flags & 1 != 0,
        friendly_fire: c.flags & 2 != 0,
        waves: c.flags & 4 != 0,
        lives: c.lives,
        free_motion: Integrator::from_code(c.integrator).expect("an integrator code"),
        round_ticks: c.round_ticks,
        score_limit: c.score_limit,
    };
    assert_eq!(config_back, config);
    let mut w = World::try_new_revealed(config_back).expect("a valid config");
    let mut held: [Option<Buttons>; 16] = [None; 16];
    let (mut ri, mut ki, mut hi, mut checked) = (0, 0, 0, 0);
    for t in 0..r.to {
        while ki < r.keys.len() && r.keys[ki].tick <= t {
            let k = r.keys[ki];
            let kind = KeyKind::from_code(k.kind).expect("a key kind");
            w.reveal(
                KeyId {
                    kind,
                    n: u64::from(k.n),
                },
                k.key,
            )
            .expect("a revealed world takes keys");
            ki += 1;
        }
        while ri < r.records.len() && r.records[ri].tick == t {
            let x = r.records[ri];
            let p = PlayerId::new(x.slot).expect("a slot");
            match x.op {
                LogOp::Join => {
                    w.join(p).expect("a free slot");
                    held[p.index()] = Some(Buttons::NONE);
                }
                LogOp::Leave => {
                    w.leave(p).expect("a present player");
                    held[p.index()] = None;
                }
                LogOp::Buttons(b) => {
                    held[p.index()] = Some(Buttons::from_bits(b).expect("4 bits"));
                }
            }
            ri += 1;
        }
        let inputs: Vec<Input> = (0..16u8)
            .filter_map(|i| {
                let b = held[usize::from(i)]?;
                Some(Input {
                    tick: u64::from(t),
                    player: PlayerId::new(i)?,
                    buttons: b,
                })
            })
            .collect();
        w.try_step(&inputs)
            .unwrap_or_else(|e| panic!("the log lacks a key: {e}"));
        while hi < r.hashes.len() && r.hashes[hi].tick == t + 1 {
            assert_eq!(w.state_hash(), r.hashes[hi].hash, "hash at tick {}", t + 1);
            checked += 1;
            hi += 1;
        }
    }
    assert_eq!(ri, r.records.len(), "every record applied");
    checked
}

#[test]
fn spectators_get_a_log_that_resimulates_to_the_servers_hashes_and_players_none() {
    let t0 = Instant::now();
    let settings = MatchSettings {
        id: "log".into(),
        config: MatchConfig::new(SurfaceKind::Genus2),
        max_players: 8,
        snapshot_rate: 30,
        empty_timeout: Duration::from_secs(60),
        data_dir: "replays".into(),
        seed: 99,
        bots: 3,
        spectator_delay_seconds: 0,
    };
    let config = settings.config;
    let metrics = Metrics::register(&mut prometheus_client::registry::Registry::default());
    let mut g = Game::new(settings, metrics, t0);
    let player = link(Role::Player);
    g.join(1, Role::Player, "pia", None, player.clone())
        .expect("a free slot");
    let early = link(Role::Spectator);
    g.join(2, Role::Spectator, "sam", None, early.clone())
        .expect("room");
    let late = link(Role::Spectator);
    let (mut pr, mut er, mut lr) = (
        Received::default(),
        Received::default(),
        Received::default(),
    );
    for t in 0..1500u64 {
        if t == 700 {
            g.join(3, Role::Spectator, "lou", None, late.clone())
                .expect("room");
        }
        let b = [1u8, 4, 5, 8, 12, 0][(t / 20 % 6) as usize];
        g.input(1, (t + 1) as u32, &[b]);
        g.step(t0);
        drain(&player, &mut pr);
        drain(&early, &mut er);
        if t >= 700 {
            drain(&late, &mut lr);
        }
    }
    assert_eq!(pr.chunks, 0, "players never get the log");
    for (name, r) in [("early", &er), ("late", &lr)] {
        assert!(
            r.to >= 1440,
            "{name} is at most an interval behind: {}",
            r.to
        );
        assert!(
            r.keys.iter().any(|k| k.kind == KeyKind::Wave.code()),
            "{name}: a wave key"
        );
        let checked = resimulate(config, r);
        assert!(checked >= 20, "{name}: {checked} hashes checked");
    }
    assert_eq!(er.records, lr.records, "the catch-up is the same log");
    assert!(lr.chunks > 1, "the late spectator's log came in chunks");
    // No key is published before its tick is in the log.
    assert!(er.keys.iter().all(|k| k.tick < er.to));
}

/// The log's cost per spectator in an 8-bot match on each surface (one minute): printed, and
/// bounded so that a change that bloats it fails.
#[test]
fn the_log_of_an_eight_bot_match_costs_a_spectator_little() {
    for kind in SurfaceKind::ALL {
        let t0 = Instant::now();
        let settings = MatchSettings {
            id: "cost".into(),
            config: MatchConfig::new(kind),
            max_players: 8,
            snapshot_rate: 30,
            empty_timeout: Duration::from_secs(60),
            data_dir: "replays".into(),
            seed: 5,
            bots: 8,
            spectator_delay_seconds: 0,
        };
        let metrics = Metrics::register(&mut prometheus_client::registry::Registry::default());
        let mut g = Game::new(settings, metrics, t0);
        let s = link(Role::Spectator);
        g.join(1, Role::Spectator, "sam", None, s.clone())
            .expect("room");
        let (mut bytes, mut messages, mut r) = (0usize, 0usize, Received::default());
        for _ in 0..3600 {
            g.step(t0);
            let mut p = Pending::default();
            if s.outbox.take(&mut p).now_or_never().is_some() {
                for m in &p.control {
                    if let ServerMsg::MatchLog(l) = ServerMsg::decode(m).expect("decodes") {
                        assert!(l.from == r.to);
                        r.to = l.to;
                        bytes += m.len();
                        messages += 1;
                    }
                }
            }
        }
        let per_second = bytes as f64 / 60.0;
        println!(
            "{kind}: MatchLog {per_second:.0} B/s per spectator ({messages} messages, {bytes} B in 60 s)"
        );
        assert!(per_second < 2000.0, "{kind}: {per_second} B/s");
        assert!(r.to >= 3570);
    }
}

/// A spectator that stops reading fills its control queue: the log it is sent later resumes
/// where what it did receive ended, with no gap, and still re-simulates to the hashes.
#[test]
fn a_stalled_spectator_resumes_its_log_without_a_gap() {
    let t0 = Instant::now();
    let settings = MatchSettings {
        id: "stall".into(),
        config: MatchConfig::new(SurfaceKind::Torus),
        max_players: 8,
        snapshot_rate: 30,
        empty_timeout: Duration::from_secs(60),
        data_dir: "replays".into(),
        seed: 3,
        bots: 6,
        spectator_delay_seconds: 0,
    };
    let config = settings.config;
    let metrics = Metrics::register(&mut prometheus_client::registry::Registry::default());
    let mut g = Game::new(settings, metrics, t0);
    let s = link(Role::Spectator);
    g.join(1, Role::Spectator, "sam", None, s.clone())
        .expect("room");
    let mut r = Received::default();
    for t in 0..2400u64 {
        g.step(t0);
        // Not read for ticks 200..1500: its control queue fills and messages are refused.
        if !(200..1500).contains(&t) {
            drain(&s, &mut r);
        }
    }
    assert!(r.to >= 2370, "caught up: {}", r.to);
    assert!(resimulate(config, &r) >= 30);
}
