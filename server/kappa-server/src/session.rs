//! One session, over any transport ([`crate::transport`]: WebSocket or WebTransport): the `Join`
//! handshake, then a reader (client messages → match commands, with rate limiting and
//! validation) and a writer (the newest snapshot, control messages).
//! A misbehaving client gets an `Error` with its SPEC code and a close; it never affects the match.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use bytes::Bytes;
use kappa_proto::consts::{ERR_JOIN_EXPECTED, IDLE_TIMEOUT_SECONDS, KICK_TIMEOUT, SPECTATOR_BATCH};
use kappa_proto::msg::{Role, ServerMsg};
use kappa_proto::session::{Action, Frame, ServerSession, Violation as MachineViolation};
use tokio::sync::oneshot;
use tokio::time::Instant;
use tracing::{debug, info};

use crate::command::{Command, ConnId, JoinRequest};
use crate::mailbox::{ClientLink, Closer, Outbox, Pending, Side};
use crate::metrics::{ErrorLabel, Metrics, RoleLabel};
use crate::registry::MatchEntry;
use crate::transport::{Inbound, Incoming, Kind, Outbound, Violation};

static NEXT_CONN: AtomicU64 = AtomicU64::new(1);

/// What the upgrade request said (the `Join` message must agree).
#[derive(Clone, Debug)]
pub struct Requested {
    /// `role=` of the URL, if given.
    pub role: Option<Role>,
    /// `name=` of the URL, if given.
    pub name: Option<String>,
}

fn from_machine(v: MachineViolation) -> Violation {
    Violation::new(v.code, v.reason.to_string())
}

/// The SPEC name of an error code (for metrics labels).
pub fn error_name(code: u16) -> &'static str {
    use kappa_proto::consts::*;
    match code {
        ERR_BAD_MESSAGE => "BAD_MESSAGE",
        ERR_UNKNOWN_TYPE => "UNKNOWN_TYPE",
        ERR_VERSION_MISMATCH => "VERSION_MISMATCH",
        ERR_OVERSIZE => "OVERSIZE",
        ERR_NOT_ALLOWED => "NOT_ALLOWED",
        ERR_BAD_TOKEN => "BAD_TOKEN",
        ERR_FLOOD => "FLOOD",
        ERR_MATCH_FULL => "MATCH_FULL",
        ERR_UNKNOWN_MATCH => "UNKNOWN_MATCH",
        ERR_BAD_NAME => "BAD_NAME",
        ERR_SERVER_FULL => "SERVER_FULL",
        ERR_JOIN_EXPECTED => "JOIN_EXPECTED",
        _ => "OTHER",
    }
}

/// Run one session to its end over `transport` (its reading and writing halves, of `kind`):
/// it must send `Join` within `join_timeout` (`--join-timeout`). `_permit` holds a place in the
/// server's connection limit.
pub async fn run<I: Inbound, O: Outbound>(
    (mut stream, sink): (I, O),
    kind: Kind,
    entry: Arc<MatchEntry>,
    requested: Requested,
    metrics: Metrics,
    join_timeout: std::time::Duration,
    _permit: tokio::sync::OwnedSemaphorePermit,
) {
    let conn: ConnId = NEXT_CONN.fetch_add(1, Ordering::Relaxed);
    let clock = Clock(Instant::now());
    let mut machine = ServerSession::new(requested.role, requested.name.as_deref(), clock.now_us());
    let join = match tokio::time::timeout(
        join_timeout,
        read_join(&mut stream, &mut machine, &clock),
    )
    .await
    {
        Ok(Ok(j)) => j,
        Ok(Err(v)) => return refuse(sink, &metrics, conn, &entry.id, v).await,
        Err(_) => {
            let v = Violation::new(ERR_JOIN_EXPECTED, "no Join within the time limit");
            return refuse(sink, &metrics, conn, &entry.id, v).await;
        }
    };
    // Spectators get their snapshots in batches, one write each; players one per interval
    // (SPEC §4.2).
    let batch = match join.role {
        Role::Player => 1,
        Role::Spectator => SPECTATOR_BATCH,
    };
    // Over datagrams a delta's baseline must be one the client acknowledged (SPEC §4.2).
    let outbox = Arc::new(match kind {
        Kind::Ws => Outbox::new(batch),
        Kind::Wt => Outbox::for_datagrams(batch),
    });
    let closer = Closer::default();
    let link = ClientLink {
        outbox: outbox.clone(),
        closer: closer.clone(),
    };
    let (reply_tx, reply_rx) = oneshot::channel();
    let role = join.role;
    let request = JoinRequest {
        conn,
        role,
        name: join.name,
        token: join.token,
        link,
        reply: reply_tx,
    };
    if entry.tx.send(Command::Join(request)).await.is_err() {
        let v = Violation::new(
            kappa_proto::consts::ERR_UNKNOWN_MATCH,
            "the match has ended",
        );
        return refuse(sink, &metrics, conn, &entry.id, v).await;
    }
    let joined = match reply_rx.await {
        Ok(Ok(j)) => j,
        Ok(Err(r)) => {
            let v = Violation::new(r.code, r.text);
            return refuse(sink, &metrics, conn, &entry.id, v).await;
        }
        Err(_) => {
            let v = Violation::new(
                kappa_proto::consts::ERR_UNKNOWN_MATCH,
                "the match has ended",
            );
            return refuse(sink, &metrics, conn, &entry.id, v).await;
        }
    };
    let role_label = RoleLabel {
        role: match role {
            Role::Player => "player",
            Role::Spectator => "spectator",
        },
        transport: kind.label(),
    };
    metrics.connections.get_or_create(&role_label).inc();
    metrics.bytes_out.inc_by(joined.welcome.len() as u64);
    let mut reason: &'static str = "ended";
    let mut cut_off = false;
    let mut sink = sink;
    if sink.control(joined.welcome).await && sink.flush().await {
        let counters = WriteCounters {
            writes: metrics.snapshot_writes.get_or_create(&role_label).clone(),
            snapshots: metrics.snapshots_written.get_or_create(&role_label).clone(),
        };
        let mut writer = tokio::spawn(write_loop(sink, outbox.clone(), closer.clone(), counters));
        machine.admitted(role);
        let end = read_loop(
            &mut stream,
            &mut machine,
            &clock,
            &entry,
            conn,
            &outbox,
            &closer,
        )
        .await;
        if let Ok(r) = end {
            reason = r;
        }
        if let Err(v) = &end {
            reason = error_name(v.code);
            debug!(match_id = %entry.id, conn, code = v.code, text = %v.text, "protocol error");
            metrics
                .protocol_errors
                .get_or_create(&ErrorLabel {
                    error: error_name(v.code),
                })
                .inc();
            let msg = ServerMsg::Error {
                code: v.code,
                text: &v.text,
            };
            match msg.encode_vec() {
                Ok(b) => closer.close_with(Bytes::from(b)),
                Err(_) => closer.close(),
            }
        } else {
            closer.close();
        }
        let _ = entry.tx.send(Command::Leave { conn }).await;
        // The writer sends the last message and closes; a peer that does not read is cut off.
        if tokio::time::timeout(Duration::from_secs(5), &mut writer)
            .await
            .is_err()
        {
            writer.abort();
            cut_off = true;
        }
    } else {
        reason = "welcome not delivered";
        let _ = entry.tx.send(Command::Leave { conn }).await;
    }
    metrics.connections.get_or_create(&role_label).dec();
    // reason: a SPEC error name, "TIMEOUT" (idle kick), or "ended" (the peer closed, a kick, the
    // match ended);
    // cut_off: the writer was aborted because the peer stopped reading.
    info!(match_id = %entry.id, conn, ?role, transport = kind.label(), reason, cut_off, "session closed");
}

struct JoinFields {
    role: Role,
    name: String,
    token: Option<kappa_proto::msg::Token>,
}

fn as_frame(m: &Incoming) -> Frame<'_> {
    match m {
        Incoming::Binary(b) => Frame::Binary(b),
        Incoming::Text => Frame::Text,
        Incoming::Control => Frame::Control,
    }
}

async fn read_join<I: Inbound>(
    stream: &mut I,
    machine: &mut ServerSession,
    clock: &Clock,
) -> Result<JoinFields, Violation> {
    loop {
        let Some(msg) = stream.next().await? else {
            return Err(Violation::new(ERR_JOIN_EXPECTED, "closed before Join"));
        };
        match machine.on_frame(clock.now_us(), as_frame(&msg)) {
            Ok(Action::Join { role, token, name }) => {
                return Ok(JoinFields {
                    role,
                    name: name.to_owned(),
                    token,
                });
            }
            Ok(_) => continue,
            Err(v) => return Err(from_machine(v)),
        }
    }
}

/// Microseconds since the session started: the state machine's clock.
struct Clock(Instant);

impl Clock {
    fn now_us(&self) -> u64 {
        u64::try_from(self.0.elapsed().as_micros()).unwrap_or(u64::MAX)
    }
}

async fn refuse<O: Outbound>(
    sink: O,
    metrics: &Metrics,
    conn: ConnId,
    match_id: &str,
    v: Violation,
) {
    debug!(match_id, conn, code = v.code, text = %v.text, "refused");
    metrics
        .protocol_errors
        .get_or_create(&ErrorLabel {
            error: error_name(v.code),
        })
        .inc();
    let msg = ServerMsg::Error {
        code: v.code,
        text: &v.text,
    };
    sink.finish(msg.encode_vec().ok().map(|b| (Bytes::from(b), v.code)))
        .await;
}

async fn read_loop<I: Inbound>(
    stream: &mut I,
    machine: &mut ServerSession,
    clock: &Clock,
    entry: &MatchEntry,
    conn: ConnId,
    outbox: &Outbox,
    closer: &Closer,
) -> Result<&'static str, Violation> {
    let idle = Duration::from_secs(u64::from(IDLE_TIMEOUT_SECONDS));
    // One cancellation wait and one timer for the whole session: a client sends ~31 messages a
    // second, and a fresh timeout per message would be a timer-wheel insert and removal each.
    // The timer fires `idle` after the last message it knows of and, if a message came since,
    // is set again from that one.
    let closed = closer.closed(Side::Reader);
    tokio::pin!(closed);
    let mut last_heard = Instant::now();
    let timer = tokio::time::sleep_until(last_heard + idle);
    tokio::pin!(timer);
    loop {
        let next = tokio::select! {
            biased;
            () = &mut closed => return Ok("ended"),
            () = &mut timer => {
                if last_heard.elapsed() < idle {
                    timer.as_mut().reset(last_heard + idle);
                    continue;
                }
                // Idle: a kick, not a protocol error.
                let kick = ServerMsg::Kick {
                    code: KICK_TIMEOUT,
                    text: "nothing received for too long",
                };
                if let Ok(b) = kick.encode_vec() {
                    closer.close_with(Bytes::from(b));
                }
                return Ok("TIMEOUT");
            }
            r = stream.next() => r,
        };
        last_heard = Instant::now();
        let msg = match next {
            Ok(None) => return Ok("ended"),
            Err(v) => return Err(v),
            Ok(Some(m)) => m,
        };
        let cmd = match machine.on_frame(clock.now_us(), as_frame(&msg)) {
            Err(v) => return Err(from_machine(v)),
            Ok(Action::None | Action::Join { .. }) => continue,
            Ok(Action::Input { tick, buttons }) => Command::Input {
                conn,
                tick,
                buttons: buttons.to_vec(),
            },
            Ok(Action::Ack { tick }) => {
                if tick == 0 {
                    outbox.wants_keyframe.store(true, Ordering::Release);
                } else {
                    outbox.acked.fetch_max(u64::from(tick), Ordering::AcqRel);
                }
                continue;
            }
            Ok(Action::Ping { nonce }) => {
                // A spectator's Pong carries the tick it watches (behind the live one with a
                // spectator delay).
                let spectator = machine.role() == Some(Role::Spectator);
                let tick = {
                    let o = entry.occupancy.lock().unwrap_or_else(|e| e.into_inner());
                    if spectator { o.spectator_tick } else { o.tick }
                };
                let pong = ServerMsg::Pong {
                    nonce,
                    tick: u32::try_from(tick).unwrap_or(u32::MAX),
                };
                if let Ok(b) = pong.encode_vec() {
                    // Dropped when the queue is full: a flood of pings gets fewer pongs.
                    let _ = outbox.push_control(Bytes::from(b));
                }
                continue;
            }
        };
        if entry.tx.send(cmd).await.is_err() {
            return Ok("ended");
        }
    }
}

/// The writer's metrics, looked up once per session.
struct WriteCounters {
    writes: prometheus_client::metrics::counter::Counter,
    snapshots: prometheus_client::metrics::counter::Counter,
}

async fn write_loop<O: Outbound>(
    mut sink: O,
    outbox: Arc<Outbox>,
    closer: Closer,
    counters: WriteCounters,
) {
    // Made once: a fresh `closed()` per wake-up would register again each time.
    let closed = closer.closed(Side::Writer);
    tokio::pin!(closed);
    let mut batch = Pending::default();
    loop {
        // Wait for a complete batch; then send everything there is in one write. The match
        // queues an interval's events and roster with its snapshot, so they leave together:
        // one write per player per interval, one per spectator per batch of snapshots.
        tokio::select! {
            biased;
            () = &mut closed => break,
            () = outbox.take(&mut batch) => {}
        }
        let mut ok = true;
        let mut written = 0;
        let mut control = batch.control.drain(..);
        let mut fed = 0;
        // Each snapshot after the control messages queued ahead of it (its interval's events).
        for (before, slot) in batch.snapshots.drain(..) {
            for m in control.by_ref().take(before.saturating_sub(fed)) {
                fed += 1;
                if ok {
                    ok = sink.control(m).await;
                }
            }
            for part in slot.parts.iter() {
                if !ok {
                    break;
                }
                ok = sink.snapshot(part.clone()).await;
            }
            written += 1;
        }
        for m in control {
            if ok {
                ok = sink.control(m).await;
            }
        }
        ok = ok && sink.flush().await;
        if !ok {
            closer.close();
            break;
        }
        if written > 0 {
            counters.writes.inc();
            counters.snapshots.inc_by(written);
        }
    }
    let last = closer.take_last().map(|last| {
        // Kick and Error start with type, then the u16 code.
        let code = u16::from_le_bytes([
            last.get(1).copied().unwrap_or(0),
            last.get(2).copied().unwrap_or(0),
        ]);
        (last, code)
    });
    sink.finish(last).await;
}
