//! The host's spectator delay on a [`Game`] alone: delayed spectators get snapshots, events and
//! a MatchLog of the mirror's ticks only (never past the live tick less the delay), the
//! mirror's hashes equal the live world's through bots, joins, leaves and ended rounds, a late
//! spectator gets the mirror's keyframe and its log from tick 0, the lobby's board and the
//! spectators' Pong tick come from the mirror, and a match without a delay has no mirror; a
//! property test drives random delays, seeds, bots, joins, leaves and buttons.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use futures_util::FutureExt;
use kappa_geom::SurfaceKind;
use kappa_proto::LogOp;
use kappa_proto::consts::REJOIN_GRACE_SECONDS;
use kappa_proto::msg::{Role, ServerMsg};
use kappa_proto::snapshot::SnapshotHeader;
use kappa_sim::MatchConfig;

use super::livelog_tests::{Received, absorb, link, resimulate};
use super::{Game, MatchSettings};
use crate::mailbox::{ClientLink, Pending};
use crate::metrics::Metrics;

fn settings(config: MatchConfig, bots: u8, delay_seconds: u32) -> MatchSettings {
    MatchSettings {
        id: "delay".into(),
        config,
        max_players: 8,
        snapshot_rate: 30,
        empty_timeout: Duration::from_secs(3600),
        data_dir: "replays".into(),
        seed: 4242,
        bots,
        spectator_delay_seconds: delay_seconds,
    }
}

fn game(config: MatchConfig, bots: u8, delay_seconds: u32, t0: Instant) -> (Game, Metrics) {
    let m = Metrics::register(&mut prometheus_client::registry::Registry::default());
    (
        Game::new(settings(config, bots, delay_seconds), m.clone(), t0),
        m,
    )
}

/// What one client has received.
#[derive(Default)]
struct Seen {
    snapshots: Vec<SnapshotHeader>,
    /// The tick of each Events message.
    events: Vec<u32>,
    log: Received,
}

/// Take what the writer could take now.
fn drain(l: &ClientLink, s: &mut Seen) {
    let mut p = Pending::default();
    if l.outbox.take(&mut p).now_or_never().is_none() {
        return;
    }
    for m in &p.control {
        if let ServerMsg::Events { tick, .. } = ServerMsg::decode(m).expect("decodes") {
            s.events.push(tick);
        }
    }
    absorb(&p.control, &mut s.log);
    for (_, snap) in &p.snapshots {
        match ServerMsg::decode(&snap.parts[0]).expect("snapshot decodes") {
            ServerMsg::Snapshot(x) => s.snapshots.push(x.header),
            other => panic!("expected a Snapshot, got {other:?}"),
        }
    }
}

fn welcome_tick(joined: &crate::command::Joined) -> u32 {
    match ServerMsg::decode(&joined.welcome).expect("welcome decodes") {
        ServerMsg::Welcome(w) => w.tick,
        other => panic!("expected a Welcome, got {other:?}"),
    }
}

/// Delay 2 s: at every live tick T, what the spectator holds is of ticks ≤ T − 120 (snapshots,
/// events, the log's end, keys and hashes), the player's snapshots are live, the spectator's
/// log re-simulates, and its hashes are the live world's.
#[test]
fn a_delayed_spectator_gets_nothing_past_the_live_tick_less_the_delay() {
    const D: u64 = 120;
    let t0 = Instant::now();
    let config = MatchConfig::new(SurfaceKind::Genus2);
    let (mut g, metrics) = game(config, 3, 2, t0);
    let player = link(Role::Player);
    let pj = g
        .join(1, Role::Player, "pia", None, player.clone())
        .expect("a slot");
    let spectator = link(Role::Spectator);
    let sj = g
        .join(2, Role::Spectator, "sam", None, spectator.clone())
        .expect("room");
    assert_eq!((welcome_tick(&pj), welcome_tick(&sj)), (0, 0));
    let (mut ps, mut ss) = (Seen::default(), Seen::default());
    let mut live_hashes = BTreeMap::new();
    for t in 0..1800u64 {
        let b = [1u8, 4, 5, 8, 12, 0][(t / 20 % 6) as usize];
        g.input(1, (t + 1) as u32, &[b]);
        if let Some((tick, h)) = g.step(t0) {
            live_hashes.insert(tick, h);
        }
        let live = g.tick();
        let occ = g.occupancy();
        assert_eq!(occ.spectator_tick, live.saturating_sub(D));
        assert_eq!(occ.spectator_wait_ticks, D.saturating_sub(live));
        drain(&player, &mut ps);
        drain(&spectator, &mut ss);
        let bound = live.saturating_sub(D);
        let bound32 = u32::try_from(bound).expect("short");
        assert!(
            ss.snapshots.iter().all(|h| u64::from(h.tick) <= bound),
            "T = {live}"
        );
        assert!(ss.events.iter().all(|&e| e <= bound32), "T = {live}");
        assert!(ss.log.to <= bound32, "log to {} at T = {live}", ss.log.to);
        assert!(ss.log.keys.iter().all(|k| k.tick < ss.log.to.max(1)));
        assert!(ss.log.hashes.iter().all(|h| h.tick <= ss.log.to));
        if live < D {
            assert!(
                ss.snapshots.is_empty() && ss.log.chunks == 0,
                "nothing before the start"
            );
        }
    }
    let last = |s: &Seen| u64::from(s.snapshots.last().expect("snapshots").tick);
    assert_eq!(last(&ps), 1800, "the player watches live");
    assert!(
        last(&ss) >= 1800 - D - 8,
        "the spectator is D behind: {}",
        last(&ss)
    );
    assert!(!ss.events.is_empty(), "the spectator got events");
    assert!(
        ss.log.keys.iter().any(|k| k.tick > 0),
        "keys drawn on the way"
    );
    let checked = resimulate(config, &ss.log);
    assert!(checked >= 20, "{checked} hashes re-simulated");
    for h in &ss.log.hashes {
        assert_eq!(
            live_hashes.get(&u64::from(h.tick)),
            Some(&h.hash),
            "tick {}",
            h.tick
        );
    }
    assert_eq!(metrics.mirror_hash_mismatches.get(), 0);
}

/// A PvP match of short rounds with one life, bots, and players who join, play and drop (their
/// slot freed after the grace): over six minutes the mirror's hash equals the live one at every
/// hashed tick, and rounds end in the mirror too.
#[test]
fn the_mirror_keeps_the_live_hashes_through_joins_leaves_and_rounds() {
    let t0 = Instant::now();
    let config = MatchConfig {
        pvp: true,
        lives: 1,
        round_ticks: 40 * 60,
        ..MatchConfig::new(SurfaceKind::Torus)
    };
    let (mut g, metrics) = game(config, 4, 10, t0);
    let spectator = link(Role::Spectator);
    g.join(100, Role::Spectator, "sam", None, spectator.clone())
        .expect("room");
    let mut ss = Seen::default();
    let mut live_hashes = BTreeMap::new();
    let grace = u64::from(REJOIN_GRACE_SECONDS) * 60;
    let mut now = t0;
    let tick_len = Duration::from_nanos(1_000_000_000 / 60);
    for t in 0..(6 * 60 * 60u64) {
        // A player joins every 60 s and leaves 10 s later (its slot freed 30 s after that).
        let conn = 1 + t / 3600;
        if t % 3600 == 0 {
            g.join(conn, Role::Player, "pia", None, link(Role::Player))
                .expect("a slot");
        }
        if t % 3600 == 600 {
            g.leave(now, conn);
        }
        g.input(
            conn,
            (t + 1) as u32,
            &[[1u8, 5, 9, 2][(t / 30 % 4) as usize]],
        );
        if let Some((tick, h)) = g.step(now) {
            live_hashes.insert(tick, h);
        }
        now += tick_len;
        drain(&spectator, &mut ss);
    }
    assert!(600 + grace < 3600, "the grace ends before the next join");
    let m = g.mirror.as_ref().expect("a delayed match has a mirror");
    assert_eq!(m.tick(), g.tick() - 600);
    assert!(m.world.round().number >= 3, "rounds ended in the mirror");
    let mut compared = 0;
    for h in &ss.log.hashes {
        assert_eq!(
            live_hashes.get(&u64::from(h.tick)),
            Some(&h.hash),
            "tick {}",
            h.tick
        );
        compared += 1;
    }
    assert!(compared >= 300, "{compared} hashes compared");
    let leaves = ss
        .log
        .records
        .iter()
        .filter(|r| r.op == LogOp::Leave)
        .count();
    assert!(leaves >= 4, "slots freed in the mirror: {leaves}");
    assert_eq!(metrics.mirror_hash_mismatches.get(), 0);
    let checked = resimulate(config, &ss.log);
    assert!(checked >= 300, "the log re-simulates: {checked}");
}

/// A spectator joining at live tick 1000 of a 5-s delayed match is welcomed at the mirror's
/// tick, gets a keyframe of the mirror first and the log from tick 0.
#[test]
fn a_late_spectator_gets_the_mirrors_keyframe_and_its_log_from_tick_0() {
    let t0 = Instant::now();
    let config = MatchConfig::new(SurfaceKind::Elliptic);
    let (mut g, _) = game(config, 3, 5, t0);
    for _ in 0..1000 {
        g.step(t0);
    }
    let late = link(Role::Spectator);
    let j = g
        .join(1, Role::Spectator, "lou", None, late.clone())
        .expect("room");
    assert_eq!(welcome_tick(&j), 700);
    let mut s = Seen::default();
    for _ in 0..600 {
        g.step(t0);
        drain(&late, &mut s);
    }
    let first = s.snapshots.first().expect("snapshots");
    assert!(
        first.is_keyframe() && first.tick > 700 && first.tick <= 710,
        "{first:?}"
    );
    assert!(s.snapshots.iter().all(|h| h.tick <= 1300));
    assert!(s.log.chunks > 0 && s.log.to <= 1300);
    assert!(resimulate(config, &s.log) >= 10);
}

/// The lobby's board of a delayed match follows the mirror's scores, never the live ones.
#[test]
fn the_lobby_board_of_a_delayed_match_comes_from_the_mirror() {
    let t0 = Instant::now();
    let (mut g, _) = game(MatchConfig::new(SurfaceKind::Torus), 4, 30, t0);
    let mut differed = false;
    for _ in 0..(90 * 60) {
        g.step(t0);
        let m = g.mirror.as_ref().expect("mirror");
        let want = super::leaders::top(m.world.players().map(|p| (p.id.index(), p.score)));
        let got: Vec<u32> = g.occupancy().leaders.iter().map(|l| l.score).collect();
        assert_eq!(got, want.iter().map(|w| w.1).collect::<Vec<_>>());
        let live = super::leaders::top(g.world.players().map(|p| (p.id.index(), p.score)));
        differed |= live != want;
    }
    assert!(
        differed,
        "the live board ran ahead of the mirror's at some point"
    );
}

/// Without a delay there is no mirror: spectators watch live.
#[test]
fn no_delay_no_mirror() {
    let t0 = Instant::now();
    let (mut g, _) = game(MatchConfig::new(SurfaceKind::Torus), 2, 0, t0);
    let s = link(Role::Spectator);
    g.join(1, Role::Spectator, "sam", None, s.clone())
        .expect("room");
    let mut seen = Seen::default();
    for _ in 0..120 {
        g.step(t0);
        drain(&s, &mut seen);
    }
    assert!(g.mirror.is_none());
    assert_eq!(g.occupancy().spectator_tick, g.tick());
    assert!(seen.snapshots.last().expect("snapshots").tick >= 112);
}

/// The check itself: a live hash the mirror's differs from is a mismatch, an equal one is not.
#[test]
fn a_mirror_hash_unlike_the_live_one_is_a_mismatch() {
    let mut m = super::mirror::Mirror::new(MatchConfig::new(SurfaceKind::Torus), 1, 60, 2);
    m.note_live_hash(60, 0xabc);
    m.note_live_hash(120, 0xdef);
    assert!(m.check_hash(60, 0xabc));
    assert!(!m.check_hash(120, 0x123));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 6, ..Default::default() })]

    /// Any delay, bots, and players joining, pressing buttons and leaving (slots freed after the
    /// grace, which the instants passed in run through 3× faster than the ticks) in a PvP match of
    /// 10-s rounds: the mirror's hash at each of its hashed ticks is the live one.
    #[test]
    fn the_mirror_follows_any_joins_leaves_and_buttons(
        delay in 1u32..=3,
        bots in 0u8..=3,
        seed in 0u64..1000,
        plan in proptest::collection::vec((0u64..1200, 0u8..3, 0u8..16), 1..12),
    ) {
        let t0 = Instant::now();
        let config = MatchConfig {
            pvp: true,
            lives: 2,
            round_ticks: 600,
            ..MatchConfig::new(SurfaceKind::Torus)
        };
        let mut s = settings(config, bots, delay);
        s.seed = seed;
        let metrics = Metrics::register(&mut prometheus_client::registry::Registry::default());
        let mut g = Game::new(s, metrics.clone(), t0);
        let d = u64::from(delay) * 60;
        let mut live_hashes = BTreeMap::new();
        let mut conns: Vec<u64> = Vec::new();
        let mut next_conn = 1;
        for t in 0..(1200 + d) {
            let now = t0 + Duration::from_millis(t * 50);
            for &(at, what, b) in &plan {
                if at != t {
                    continue;
                }
                match what {
                    0 => {
                        if g.join(next_conn, Role::Player, "pia", None, link(Role::Player)).is_ok() {
                            conns.push(next_conn);
                        }
                        next_conn += 1;
                    }
                    1 => {
                        if let Some(c) = conns.pop() {
                            g.leave(now, c);
                        }
                    }
                    _ => {
                        for &c in &conns {
                            g.input(c, (t + 1) as u32, &[b]);
                        }
                    }
                }
            }
            if let Some((tick, h)) = g.step(now) {
                live_hashes.insert(tick, h);
            }
        }
        let m = g.mirror.as_ref().expect("a mirror");
        proptest::prop_assert_eq!(m.tick(), 1200);
        proptest::prop_assert_eq!(Some(&m.world.state_hash()), live_hashes.get(&1200));
        proptest::prop_assert_eq!(metrics.mirror_hash_mismatches.get(), 0);
    }
}
