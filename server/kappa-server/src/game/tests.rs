//! The match rules, tested on a [`Game`] alone: no sockets, no runtime, no clock — each test
//! makes up the instants it passes in. Joins answer the `Welcome` a client would decode;
//! what the match sends is read back from the clients' outboxes and closers.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use futures_util::FutureExt;
use kappa_geom::SurfaceKind;
use kappa_proto::consts::{
    ERR_BAD_TOKEN, ERR_MATCH_FULL, KICK_MATCH_ENDED, KICK_REPLACED, KICK_SHUTTING_DOWN,
    MAX_SPECTATORS_PER_MATCH, REJOIN_GRACE_SECONDS, SPECTATOR_BATCH,
};
use kappa_proto::msg::{Role, ServerMsg, Token};
use kappa_proto::snapshot::SnapshotHeader;
use kappa_sim::{MatchConfig, Replay};

use super::{Game, MatchSettings};
use crate::command::{ConnId, Joined, Refusal};
use crate::config::MAX_INPUT_LEAD_TICKS;
use crate::mailbox::{ClientLink, Closer, OUTBOX_BATCHES, Outbox, Pending};
use crate::metrics::Metrics;

/// The empty-match timeout of these tests.
const EMPTY_TIMEOUT: Duration = Duration::from_secs(60);
/// The rejoin grace.
const GRACE: Duration = Duration::from_secs(REJOIN_GRACE_SECONDS as u64);

fn settings(max_players: u8, bots: u8) -> MatchSettings {
    MatchSettings {
        id: "test".into(),
        config: MatchConfig::new(SurfaceKind::Torus),
        max_players,
        snapshot_rate: 30,
        empty_timeout: EMPTY_TIMEOUT,
        data_dir: "replays".into(),
        seed: 7,
        bots,
        spectator_delay_seconds: 0,
    }
}

fn metrics() -> Metrics {
    Metrics::register(&mut prometheus_client::registry::Registry::default())
}

/// A match created at `t0`, with its metrics.
fn game(max_players: u8, bots: u8, t0: Instant) -> (Game, Metrics) {
    let m = metrics();
    (Game::new(settings(max_players, bots), m.clone(), t0), m)
}

/// A client's link as its session makes it: batches of 1 for a player, `SPECTATOR_BATCH` for
/// a spectator.
fn link(role: Role) -> ClientLink {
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

/// Join `conn`; its link and the answer.
fn join(
    g: &mut Game,
    conn: ConnId,
    role: Role,
    token: Option<Token>,
) -> (ClientLink, Result<Joined, Refusal>) {
    let l = link(role);
    let answer = g.join(conn, role, "ann", token, l.clone());
    (l, answer)
}

/// The slot and rejoin token of a successful join, from the `Welcome` the client receives.
fn welcomed(answer: Result<Joined, Refusal>) -> (u8, Token) {
    let joined = answer.expect("join accepted");
    match ServerMsg::decode(&joined.welcome).expect("welcome decodes") {
        ServerMsg::Welcome(w) => {
            assert_eq!(
                Some(w.slot),
                joined.slot,
                "the answer and the welcome agree"
            );
            (w.slot, w.token)
        }
        other => panic!("expected a Welcome, got {other:?}"),
    }
}

/// The code of a refused join.
fn refused(answer: Result<Joined, Refusal>) -> u16 {
    answer.expect_err("join refused").code
}

/// The code of the `Kick` a closed session got, if any.
fn kick_code(l: &ClientLink) -> Option<u16> {
    let last = l.closer.take_last()?;
    match ServerMsg::decode(&last).expect("kick decodes") {
        ServerMsg::Kick { code, .. } => Some(code),
        other => panic!("expected a Kick, got {other:?}"),
    }
}

/// The snapshot ticks of what the writer could take now (`None`: nothing is ready).
fn take(l: &ClientLink) -> Option<Vec<u64>> {
    let mut p = Pending::default();
    l.outbox.take(&mut p).now_or_never()?;
    Some(p.snapshots.iter().map(|(_, s)| s.tick).collect())
}

/// Step `g` `n` times at `now`.
fn steps(g: &mut Game, n: u64, now: Instant) {
    for _ in 0..n {
        g.step(now);
    }
}

#[test]
fn a_dropped_player_rejoins_its_slot_within_the_grace() {
    let t0 = Instant::now();
    let (mut g, _) = game(4, 0, t0);
    let (_, a) = join(&mut g, 1, Role::Player, None);
    let (slot, token) = welcomed(a);
    assert_eq!(slot, 0);
    assert_eq!(g.occupancy().players, 1);
    let left = t0 + Duration::from_secs(1);
    g.leave(left, 1);
    assert_eq!(g.occupancy().players, 0, "a dropped player is not counted");
    // A new player does not get the held slot.
    let (_, b) = join(&mut g, 2, Role::Player, None);
    assert_eq!(welcomed(b).0, 1);
    // One tick before the grace ends, the slot is still held.
    steps(&mut g, 1, left + GRACE - Duration::from_millis(17));
    let (_, again) = join(&mut g, 3, Role::Player, Some(token));
    assert_eq!(welcomed(again), (0, token), "same slot, same token");
    // Connected again: the grace no longer runs.
    steps(&mut g, 1, left + GRACE * 2);
    assert_eq!(g.occupancy().players, 2);
}

#[test]
fn a_slot_is_freed_when_the_grace_ends() {
    let t0 = Instant::now();
    let (mut g, _) = game(4, 0, t0);
    let (_, a) = join(&mut g, 1, Role::Player, None);
    let (_, token) = welcomed(a);
    let (_, b) = join(&mut g, 2, Role::Player, None);
    assert_eq!(welcomed(b).0, 1);
    g.leave(t0, 1);
    steps(&mut g, 1, t0 + GRACE);
    let (_, late) = join(&mut g, 3, Role::Player, Some(token));
    assert_eq!(refused(late), ERR_BAD_TOKEN);
    // The freed slot goes to the next new player.
    let (_, c) = join(&mut g, 4, Role::Player, None);
    let (slot, fresh) = welcomed(c);
    assert_eq!(slot, 0);
    assert_ne!(fresh, token, "a freed slot gets a new token");
}

#[test]
fn a_rejoin_replaces_the_old_connection() {
    let t0 = Instant::now();
    let (mut g, _) = game(2, 0, t0);
    let (first, a) = join(&mut g, 1, Role::Player, None);
    let (_, token) = welcomed(a);
    let (second, b) = join(&mut g, 2, Role::Player, Some(token));
    assert_eq!(welcomed(b), (0, token));
    assert!(first.closer.is_closed());
    assert_eq!(kick_code(&first), Some(KICK_REPLACED));
    assert!(!second.closer.is_closed());
    // The old session's Leave arrives after: the slot stays with the new connection.
    g.leave(t0, 1);
    steps(&mut g, 1, t0 + GRACE);
    assert_eq!(g.occupancy().players, 1);
    let (_, c) = join(&mut g, 3, Role::Player, None);
    assert_eq!(welcomed(c).0, 1, "slot 0 is still taken");
}

#[test]
fn the_replay_names_every_player_from_their_join_and_follows_a_rejoin_under_another_name() {
    let t0 = Instant::now();
    let (mut g, _) = game(3, 1, t0);
    let (_, a) = join(&mut g, 1, Role::Player, None);
    let (_, token) = welcomed(a);
    steps(&mut g, 3, t0);
    let answer = g.join(
        2,
        Role::Player,
        "ann again",
        Some(token),
        link(Role::Player),
    );
    assert_eq!(welcomed(answer).0, 1);
    steps(&mut g, 2, t0);
    let r = Replay::from_bytes(&g.finish(KICK_MATCH_ENDED).replay).expect("a replay");
    let names: Vec<(u64, u8, &str)> = r
        .names
        .iter()
        .map(|n| (n.tick, n.player.get(), n.name.as_str()))
        .collect();
    assert_eq!(names, [(0, 0, "bot 1"), (0, 1, "ann"), (3, 1, "ann again")]);
}

#[test]
fn players_fill_the_slots_after_the_bots_then_are_refused() {
    let t0 = Instant::now();
    let (mut g, _) = game(2, 1, t0);
    assert_eq!(g.occupancy().players, 1, "the bot counts");
    let (_, a) = join(&mut g, 1, Role::Player, None);
    assert_eq!(welcomed(a).0, 1);
    let (_, b) = join(&mut g, 2, Role::Player, None);
    assert_eq!(refused(b), ERR_MATCH_FULL);
    let (_, bad) = join(&mut g, 3, Role::Player, Some([9; 16]));
    assert_eq!(refused(bad), ERR_BAD_TOKEN);
    // Spectators do not take slots.
    let (_, s) = join(&mut g, 4, Role::Spectator, None);
    assert!(s.expect("spectator joins").slot.is_none());
    assert_eq!(g.occupancy().spectators, 1);
}

#[test]
fn a_late_input_is_counted_once_and_an_early_one_waits_for_its_tick() {
    let t0 = Instant::now();
    let (mut g, m) = game(2, 0, t0);
    let (_, a) = join(&mut g, 1, Role::Player, None);
    welcomed(a);
    steps(&mut g, 5, t0);
    assert_eq!(g.tick(), 5);
    // Ticks 3..=7: 3, 4 and 5 were stepped without them (late), 6 and 7 are to come.
    g.input(1, 7, &[1, 1, 1, 2, 3]);
    assert_eq!(m.inputs_late.get(), 3, "one per tick missed");
    // Resent (clients repeat their recent inputs): not counted again.
    g.input(1, 7, &[1, 1, 1, 2, 3]);
    assert_eq!(m.inputs_late.get(), 3);
    let s = g.slots[0].as_ref().expect("slot 0");
    assert_eq!(s.inputs.keys().copied().collect::<Vec<_>>(), vec![6, 7]);
    // Further ahead than the lead allows: ignored.
    g.input(1, 5 + MAX_INPUT_LEAD_TICKS as u32 + 1, &[1]);
    g.input(1, 5 + MAX_INPUT_LEAD_TICKS as u32, &[1]);
    let s = g.slots[0].as_ref().expect("slot 0");
    assert_eq!(s.inputs.len(), 3);
    assert!(s.inputs.contains_key(&(5 + MAX_INPUT_LEAD_TICKS)));
    steps(&mut g, 2, t0);
    let s = g.slots[0].as_ref().expect("slot 0");
    assert_eq!(s.input_ack, 7, "6 and 7 applied on their ticks");
    assert_eq!(s.held.bits(), 3, "the newest buttons are held");
    // An input for a tick already applied is a repeat, not late.
    g.input(1, 7, &[3]);
    g.input(1, 3, &[1]);
    assert_eq!(
        m.inputs_late.get(),
        3,
        "not newer than the newest applied: a repeat"
    );
    // A tick stepped while this input was on its way: late again.
    steps(&mut g, 3, t0);
    g.input(1, 9, &[1]);
    assert_eq!(m.inputs_late.get(), 4);
}

#[test]
fn inputs_from_spectators_and_strangers_are_ignored() {
    let t0 = Instant::now();
    let (mut g, m) = game(2, 0, t0);
    let (_, s) = join(&mut g, 1, Role::Spectator, None);
    s.expect("spectator joins");
    steps(&mut g, 5, t0);
    g.input(1, 3, &[1]);
    g.input(99, 3, &[1]);
    g.input(1, 7, &[1]);
    assert_eq!(m.inputs_late.get(), 0);
    assert!(g.slots.iter().all(Option::is_none));
}

#[test]
fn an_empty_match_ends_after_the_timeout() {
    let t0 = Instant::now();
    let (mut g, _) = game(2, 1, t0);
    assert!(!g.expired(t0 + EMPTY_TIMEOUT - Duration::from_millis(1)));
    assert!(
        g.expired(t0 + EMPTY_TIMEOUT),
        "house bots do not keep it alive"
    );
    let (_, a) = join(&mut g, 1, Role::Spectator, None);
    a.expect("spectator joins");
    assert!(!g.expired(t0 + EMPTY_TIMEOUT * 10), "someone is connected");
    let left = t0 + EMPTY_TIMEOUT * 10;
    g.leave(left, 1);
    assert!(!g.expired(left + EMPTY_TIMEOUT - Duration::from_millis(1)));
    assert!(
        g.expired(left + EMPTY_TIMEOUT),
        "the timeout runs from the last leave"
    );
}

#[test]
fn spectators_write_in_batches_spread_over_every_tick() {
    let t0 = Instant::now();
    let (mut g, _) = game(2, 0, t0);
    // 30 Hz: a snapshot every 2 ticks, a spectator's batch every 2 × SPECTATOR_BATCH ticks.
    let period = 2 * SPECTATOR_BATCH as u64;
    let spectators: Vec<ClientLink> = (0..period)
        .map(|c| {
            let (l, a) = join(&mut g, c + 1, Role::Spectator, None);
            a.expect("spectator joins");
            l
        })
        .collect();
    let (player, p) = join(&mut g, 100, Role::Player, None);
    welcomed(p);
    let mut last_write = vec![None::<u64>; spectators.len()];
    let mut last_snapshot = vec![0u64; spectators.len()];
    for _ in 0..period * 4 {
        g.step(t0);
        let tick = g.tick();
        // A player gets every snapshot on its tick, alone.
        let mine = take(&player);
        if tick.is_multiple_of(2) {
            assert_eq!(mine, Some(vec![tick]), "tick {tick}");
        } else {
            assert_eq!(mine, None, "tick {tick}");
        }
        let mut writers = 0;
        for (i, l) in spectators.iter().enumerate() {
            let Some(snaps) = take(l) else { continue };
            writers += 1;
            if let Some(prev) = last_write[i] {
                assert_eq!(tick - prev, period, "spectator {i}: one write per period");
                assert_eq!(snaps.len(), SPECTATOR_BATCH, "spectator {i}: a whole batch");
            }
            // Consecutive snapshots, none lost, each at most a period old.
            let expect: Vec<u64> = (0..snaps.len() as u64)
                .map(|k| last_snapshot[i] + 2 * (k + 1))
                .collect();
            assert_eq!(snaps, expect, "spectator {i} at tick {tick}");
            assert!(tick - snaps[0] < period);
            last_snapshot[i] = *snaps.last().expect("a batch has snapshots");
            last_write[i] = Some(tick);
        }
        if tick > period {
            assert_eq!(writers, 1, "one spectator's write per tick at tick {tick}");
        }
    }
    assert!(
        last_write.iter().all(Option::is_some),
        "every spectator wrote"
    );
}

/// The header of the first part of each snapshot the writer could take now.
fn headers(l: &ClientLink) -> Vec<SnapshotHeader> {
    let mut p = Pending::default();
    if l.outbox.take(&mut p).now_or_never().is_none() {
        return Vec::new();
    }
    p.snapshots
        .iter()
        .map(
            |(_, s)| match ServerMsg::decode(&s.parts[0]).expect("snapshot decodes") {
                ServerMsg::Snapshot(s) => s.header,
                other => panic!("expected a Snapshot, got {other:?}"),
            },
        )
        .collect()
}

#[test]
fn a_player_gets_deltas_on_what_it_has_and_a_keyframe_when_it_asks() {
    let t0 = Instant::now();
    let (mut g, _) = game(2, 0, t0);
    let (l, a) = join(&mut g, 1, Role::Player, None);
    welcomed(a);
    let mut hashed = Vec::new();
    let mut seen = Vec::new();
    for t in 1..=120u32 {
        g.input(1, t, &[1]);
        if let Some((tick, hash)) = g.step(t0) {
            assert_eq!(hash, g.state_hash());
            hashed.push(tick);
        }
        seen.extend(headers(&l));
    }
    assert_eq!(hashed, vec![60, 120], "the state hash once a second");
    assert_eq!(seen.len(), 60);
    assert!(seen[0].is_keyframe(), "nothing to build on yet");
    for pair in seen.windows(2) {
        assert_eq!(
            pair[1].baseline, pair[0].tick,
            "each on the one taken before"
        );
    }
    for h in &seen {
        assert_eq!(h.hash.is_some(), h.tick % 60 == 0, "tick {}", h.tick);
        assert_eq!(h.input_ack, h.tick, "every input applied on its tick");
    }
    // The client asks for a keyframe (Ack 0 after a CRC mismatch): the next one is.
    l.outbox.wants_keyframe.store(true, Ordering::Release);
    steps(&mut g, 2, t0);
    let h = headers(&l);
    assert_eq!(h.len(), 1);
    assert!(h[0].is_keyframe());
    assert!(!l.outbox.wants_keyframe.load(Ordering::Acquire));
    // A snapshot not taken is not a baseline: the next one chains on it in the same queue.
    steps(&mut g, 2, t0);
    steps(&mut g, 2, t0);
    let h = headers(&l);
    assert_eq!(h.iter().map(|h| h.tick).collect::<Vec<_>>(), vec![124, 126]);
    assert_eq!(h[1].baseline, 124);
    assert_eq!(h[0].baseline, 122);
}

#[test]
fn the_end_kicks_everyone_and_returns_a_replay_of_the_match() {
    for code in [KICK_SHUTTING_DOWN, KICK_MATCH_ENDED] {
        let t0 = Instant::now();
        let (mut g, _) = game(3, 1, t0);
        let (p, a) = join(&mut g, 1, Role::Player, None);
        welcomed(a);
        let (s, b) = join(&mut g, 2, Role::Spectator, None);
        b.expect("spectator joins");
        for t in 1..=90u32 {
            g.input(1, t, &[u8::from(t % 3 == 0)]);
            g.step(t0);
        }
        let hash = g.state_hash();
        let end = g.finish(code);
        assert_eq!(kick_code(&p), Some(code));
        assert_eq!(kick_code(&s), Some(code));
        assert_eq!((end.tick, end.hash), (90, hash));
        assert_eq!(
            end.path,
            std::path::Path::new("replays").join("test.kreplay")
        );
        let world = Replay::from_bytes(&end.replay)
            .expect("the replay decodes")
            .play()
            .expect("the replay plays");
        assert_eq!((world.tick(), world.state_hash()), (90, hash));
    }
}

#[test]
fn a_stuck_spectator_loses_whole_batches_and_restarts_from_a_keyframe() {
    let t0 = Instant::now();
    let (mut g, m) = game(2, 0, t0);
    let (stuck, a) = join(&mut g, 1, Role::Spectator, None);
    a.expect("spectator joins");
    // Its writer never takes: at most OUTBOX_BATCHES batches wait (its batches end on ticks
    // 4, 10, 16: ticks 2..=12 wait), the next snapshot (14) replaces them and starts a new
    // batch, released when it ends (16).
    let most = OUTBOX_BATCHES * SPECTATOR_BATCH;
    assert_eq!(most, 6, "this test counts the ticks of two batches of 3");
    steps(&mut g, 14, t0);
    assert_eq!(m.snapshots_dropped.get(), 6);
    assert!(headers(&stuck).is_empty(), "the new batch is not complete");
    steps(&mut g, 2, t0);
    let h = headers(&stuck);
    assert_eq!(h.iter().map(|h| h.tick).collect::<Vec<_>>(), vec![14, 16]);
    assert!(
        h[0].is_keyframe(),
        "encoded against what the client is known to have: nothing"
    );
    assert_eq!(h[1].baseline, 14);
    // Once its writer takes again, it is back on deltas.
    steps(&mut g, 2 * 2 * SPECTATOR_BATCH as u64, t0);
    let h = headers(&stuck);
    assert!(!h.is_empty());
    assert!(h.iter().all(|h| !h.is_keyframe()));
    assert_eq!(
        m.snapshots_dropped.get(),
        most as u64,
        "nothing dropped since"
    );
}

#[test]
fn spectators_are_refused_beyond_the_match_limit() {
    let t0 = Instant::now();
    let (mut g, _) = game(1, 0, t0);
    let limit = u64::from(MAX_SPECTATORS_PER_MATCH);
    let shared = link(Role::Spectator);
    for conn in 0..limit {
        g.join(conn, Role::Spectator, "s", None, shared.clone())
            .expect("room for a spectator");
    }
    assert_eq!(g.occupancy().spectators, MAX_SPECTATORS_PER_MATCH);
    let (_, over) = join(&mut g, limit, Role::Spectator, None);
    assert_eq!(refused(over), ERR_MATCH_FULL);
    // A player still gets its slot, and a spectator that leaves makes room.
    let (_, p) = join(&mut g, limit + 1, Role::Player, None);
    assert_eq!(welcomed(p).0, 0);
    g.leave(t0, 0);
    let (_, again) = join(&mut g, limit + 2, Role::Spectator, None);
    assert!(again.is_ok());
}

/// The events of every `Events` message the writer could take now, in order.
fn events(l: &ClientLink) -> Vec<kappa_proto::msg::Event> {
    let mut p = Pending::default();
    if l.outbox.take(&mut p).now_or_never().is_none() {
        return Vec::new();
    }
    let mut out = Vec::new();
    for m in &p.control {
        if let ServerMsg::Events { events, .. } = ServerMsg::decode(m).expect("events decode") {
            out.extend(events.iter());
        }
    }
    out
}

/// A PvP match whose rounds end on a time limit of `round_ticks`.
fn timed_game(round_ticks: u32, t0: Instant) -> Game {
    let mut s = settings(4, 0);
    s.config.pvp = true;
    s.config.round_ticks = round_ticks;
    Game::new(s, metrics(), t0)
}

#[test]
fn round_events_reach_the_wire_with_slots_and_the_results_countdown() {
    use kappa_proto::consts::{EVENT_ROUND_ENDED, EVENT_ROUND_STARTED, EVENT_STANDING};
    use kappa_proto::msg::{Event as W, RoundEnd};
    use kappa_sim::config::RESULTS_TICKS;
    let t0 = Instant::now();
    let mut g = timed_game(90, t0);
    let (l, a) = join(&mut g, 1, Role::Player, None);
    let (slot, _) = welcomed(a);
    let mut seen = Vec::new();
    for _ in 0..(90 + u64::from(RESULTS_TICKS) + 4) {
        g.step(t0);
        seen.extend(events(&l));
    }
    let rounds: Vec<W> = seen
        .iter()
        .copied()
        .filter(|e| {
            matches!(
                e,
                W::RoundStarted { .. } | W::RoundEnded { .. } | W::Standing { .. }
            )
        })
        .collect();
    assert_eq!(
        rounds.len(),
        4,
        "start, end, one standing, next start: {rounds:?}"
    );
    assert_eq!(rounds[0], W::RoundStarted { round: 1 });
    assert_eq!(
        rounds[1],
        W::RoundEnded {
            round: 1,
            reason: RoundEnd::TimeLimit,
            winner: slot,
            next_in_ticks: RESULTS_TICKS,
        }
    );
    let W::Standing {
        round,
        rank,
        slot: s,
        stats,
    } = rounds[2]
    else {
        panic!("expected a Standing, got {:?}", rounds[2]);
    };
    assert_eq!(
        (round, rank, s),
        (1, 1, slot),
        "the player's slot, ranked first"
    );
    assert!(stats.ticks_alive > 0, "the ship flew: {stats:?}");
    assert_eq!(stats.deaths, 0);
    assert_eq!(rounds[3], W::RoundStarted { round: 2 });
    // The codes the wire carries for them.
    let kinds = [EVENT_ROUND_STARTED, EVENT_ROUND_ENDED, EVENT_STANDING];
    assert_eq!(kinds, [7, 8, 9]);
}

#[test]
fn a_client_joining_during_the_results_gets_them_with_the_time_left() {
    use kappa_proto::msg::Event as W;
    use kappa_sim::config::RESULTS_TICKS;
    let t0 = Instant::now();
    let mut g = timed_game(60, t0);
    let (l, a) = join(&mut g, 1, Role::Player, None);
    let (slot, _) = welcomed(a);
    // Play the round out, then 30 ticks into the results phase.
    for _ in 0..(60 + 30) {
        g.step(t0);
        events(&l);
    }
    let (late, a) = join(&mut g, 2, Role::Player, None);
    welcomed(a);
    g.step(t0);
    g.step(t0);
    let got = events(&late);
    let Some(W::RoundEnded {
        round,
        winner,
        next_in_ticks,
        ..
    }) = got.first().copied()
    else {
        panic!("the results come first: {got:?}");
    };
    assert_eq!((round, winner), (1, slot));
    assert_eq!(
        next_in_ticks,
        RESULTS_TICKS - 30,
        "the time left when it joined"
    );
    assert!(
        matches!(got.get(1), Some(W::Standing { rank: 1, slot: s, .. }) if *s == slot),
        "{got:?}"
    );
    // The earlier client does not get them twice.
    assert!(
        !events(&l).iter().any(|e| matches!(e, W::RoundEnded { .. })),
        "no repeat for the others"
    );
    // A client joining while a round is played gets no results.
    for _ in 0..u64::from(RESULTS_TICKS) {
        g.step(t0);
        events(&late);
    }
    let (mid, a) = join(&mut g, 3, Role::Spectator, None);
    a.expect("spectator joins");
    steps(&mut g, 2, t0);
    let got = events(&mid);
    assert!(
        !got.iter()
            .any(|e| matches!(e, W::RoundEnded { .. } | W::Standing { .. })),
        "{got:?}"
    );
}

#[test]
fn a_co_op_round_ends_when_every_bot_is_out_of_lives() {
    use kappa_proto::msg::{Event as W, RoundEnd};
    let t0 = Instant::now();
    let mut s = settings(3, 2);
    s.config.lives = 1;
    let mut g = Game::new(s, metrics(), t0);
    let (l, a) = join(&mut g, 1, Role::Player, None);
    a.expect("a third slot is free");
    // Nobody steers the joined ship: the rocks get everyone within a few minutes of play.
    let mut ended = None;
    let mut standings = Vec::new();
    for _ in 0..(60 * 600) {
        g.step(t0);
        for e in events(&l) {
            match e {
                W::RoundEnded { reason, .. } => ended = Some(reason),
                W::Standing { slot, stats, .. } if ended.is_some() => standings.push((slot, stats)),
                _ => {}
            }
        }
        if ended.is_some() && standings.len() == 3 {
            break;
        }
    }
    assert_eq!(
        ended,
        Some(RoundEnd::AllOut),
        "the round ended with everyone out"
    );
    let mut slots: Vec<u8> = standings.iter().map(|s| s.0).collect();
    slots.sort_unstable();
    assert_eq!(slots, vec![0, 1, 2], "a standing per player, bots included");
    assert!(
        standings.iter().all(|(_, st)| st.deaths == 1),
        "one life each, lost: {standings:?}"
    );
}
