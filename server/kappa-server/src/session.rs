//! One WebSocket session: the `Join` handshake, then a reader (client messages → match commands,
//! with rate limiting and validation) and a writer (the newest snapshot, control messages).
//! A misbehaving client gets an `Error` with its SPEC code and a close; it never affects the match.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use axum::extract::ws::{CloseFrame, Message, WebSocket};
use bytes::Bytes;
use futures_util::stream::{SplitSink, SplitStream};
use futures_util::{SinkExt, StreamExt};
use kappa_proto::consts::{
    ERR_BAD_MESSAGE, ERR_JOIN_EXPECTED, ERR_OVERSIZE, IDLE_TIMEOUT_SECONDS, KICK_TIMEOUT,
};
use kappa_proto::msg::{Role, ServerMsg};
use kappa_proto::session::{Action, Frame, ServerSession, Violation as MachineViolation};
use tokio::sync::{mpsc, oneshot, watch};
use tokio::time::Instant;
use tracing::{debug, info};

use crate::config::{CONTROL_QUEUE_MESSAGES, JOIN_TIMEOUT};
use crate::game::{ClientLink, Closer, Command, ConnId, JoinRequest, SnapshotSlot};
use crate::metrics::{ErrorLabel, Metrics, RoleLabel};
use crate::registry::MatchEntry;

static NEXT_CONN: AtomicU64 = AtomicU64::new(1);

/// What the upgrade request said (the `Join` message must agree).
#[derive(Clone, Debug)]
pub struct Requested {
    /// `role=` of the URL, if given.
    pub role: Option<Role>,
    /// `name=` of the URL, if given.
    pub name: Option<String>,
}

/// A protocol violation: the SPEC error code and a text for the client.
#[derive(Debug)]
struct Violation {
    code: u16,
    text: String,
}

impl Violation {
    fn new(code: u16, text: impl Into<String>) -> Self {
        Self {
            code,
            text: text.into(),
        }
    }

    /// A WebSocket-level failure. The transport refuses frames beyond its limit before
    /// buffering them, and says so only in its message ("Space limit exceeded: Message too
    /// long: …"): that is `OVERSIZE`, anything else `BAD_MESSAGE`.
    fn transport(e: &axum::Error) -> Self {
        let text = e.to_string();
        let code = if text.contains("too long") || text.contains("Space limit") {
            ERR_OVERSIZE
        } else {
            ERR_BAD_MESSAGE
        };
        Self::new(code, format!("websocket: {text}"))
    }

    fn from_machine(v: MachineViolation) -> Self {
        Self::new(v.code, v.reason.to_string())
    }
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

/// Run one session to its end. `_permit` holds a place in the server's connection limit.
pub async fn run(
    socket: WebSocket,
    entry: Arc<MatchEntry>,
    requested: Requested,
    metrics: Metrics,
    _permit: tokio::sync::OwnedSemaphorePermit,
) {
    let conn: ConnId = NEXT_CONN.fetch_add(1, Ordering::Relaxed);
    let (mut sink, mut stream) = socket.split();
    let clock = Clock(Instant::now());
    let mut machine = ServerSession::new(requested.role, requested.name.as_deref(), clock.now_us());
    let join = match tokio::time::timeout(
        JOIN_TIMEOUT,
        read_join(&mut stream, &mut machine, &clock),
    )
    .await
    {
        Ok(Ok(j)) => j,
        Ok(Err(v)) => return refuse(&mut sink, &metrics, conn, &entry.id, v).await,
        Err(_) => {
            let v = Violation::new(ERR_JOIN_EXPECTED, "no Join within the time limit");
            return refuse(&mut sink, &metrics, conn, &entry.id, v).await;
        }
    };
    let (snap_tx, snap_rx) = watch::channel(SnapshotSlot::default());
    let (ctl_tx, ctl_rx) = mpsc::channel(CONTROL_QUEUE_MESSAGES);
    let closer = Closer::default();
    let sent = Arc::new(AtomicU64::new(0));
    let taken = Arc::new(AtomicU64::new(0));
    let acked = Arc::new(AtomicU64::new(0));
    let wants_keyframe = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let link = ClientLink {
        acked: acked.clone(),
        wants_keyframe: wants_keyframe.clone(),
        snapshots: snap_tx,
        control: ctl_tx.clone(),
        closer: closer.clone(),
        sent: sent.clone(),
        taken: taken.clone(),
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
        return refuse(&mut sink, &metrics, conn, &entry.id, v).await;
    }
    let joined = match reply_rx.await {
        Ok(Ok(j)) => j,
        Ok(Err(r)) => {
            let v = Violation::new(r.code, r.text);
            return refuse(&mut sink, &metrics, conn, &entry.id, v).await;
        }
        Err(_) => {
            let v = Violation::new(
                kappa_proto::consts::ERR_UNKNOWN_MATCH,
                "the match has ended",
            );
            return refuse(&mut sink, &metrics, conn, &entry.id, v).await;
        }
    };
    let role_label = RoleLabel {
        role: match role {
            Role::Player => "player",
            Role::Spectator => "spectator",
        },
    };
    metrics.connections.get_or_create(&role_label).inc();
    metrics.bytes_out.inc_by(joined.welcome.len() as u64);
    let mut reason: &'static str = "ended";
    let mut cut_off = false;
    if sink.send(Message::Binary(joined.welcome)).await.is_ok() {
        let mut writer = tokio::spawn(write_loop(
            sink,
            snap_rx,
            ctl_rx,
            closer.clone(),
            sent,
            taken,
        ));
        machine.admitted(role);
        let link = Acks {
            acked,
            wants_keyframe,
        };
        let end = read_loop(
            &mut stream,
            &mut machine,
            &clock,
            &entry,
            conn,
            &ctl_tx,
            &closer,
            &link,
        )
        .await;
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
    // reason: a SPEC error name, or "ended" (the peer closed, a kick, the match ended);
    // cut_off: the writer was aborted because the peer stopped reading.
    info!(match_id = %entry.id, conn, ?role, reason, cut_off, "session closed");
}

struct JoinFields {
    role: Role,
    name: String,
    token: Option<kappa_proto::msg::Token>,
}

/// The next frame from the transport, as the state machine sees it; `Err` for a transport
/// failure, `Ok(None)` for the end of the stream.
async fn next_frame(stream: &mut SplitStream<WebSocket>) -> Result<Option<Message>, Violation> {
    match stream.next().await {
        Some(Ok(Message::Close(_))) | None => Ok(None),
        Some(Ok(m)) => Ok(Some(m)),
        Some(Err(e)) => Err(Violation::transport(&e)),
    }
}

fn as_frame(m: &Message) -> Frame<'_> {
    match m {
        Message::Binary(b) => Frame::Binary(b),
        Message::Text(_) => Frame::Text,
        _ => Frame::Control,
    }
}

async fn read_join(
    stream: &mut SplitStream<WebSocket>,
    machine: &mut ServerSession,
    clock: &Clock,
) -> Result<JoinFields, Violation> {
    loop {
        let Some(msg) = next_frame(stream).await? else {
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
            Err(v) => return Err(Violation::from_machine(v)),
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

async fn refuse(
    sink: &mut SplitSink<WebSocket, Message>,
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
    if let Ok(b) = msg.encode_vec() {
        let _ = sink.send(Message::Binary(Bytes::from(b))).await;
    }
    let _ = sink.send(Message::Close(Some(close_frame(v.code)))).await;
}

fn close_frame(code: u16) -> CloseFrame {
    CloseFrame {
        // 1008 "policy violation" for protocol errors, 1000 for kicks.
        code: if code < 100 { 1008 } else { 1000 },
        reason: "".into(),
    }
}

/// Where the reader records acknowledgements for the match to read (see [`ClientLink::acked`]).
struct Acks {
    acked: Arc<AtomicU64>,
    wants_keyframe: Arc<std::sync::atomic::AtomicBool>,
}

#[expect(
    clippy::too_many_arguments,
    reason = "the session's parts, passed down once"
)]
async fn read_loop(
    stream: &mut SplitStream<WebSocket>,
    machine: &mut ServerSession,
    clock: &Clock,
    entry: &MatchEntry,
    conn: ConnId,
    ctl: &mpsc::Sender<Bytes>,
    closer: &Closer,
    link: &Acks,
) -> Result<(), Violation> {
    let idle = Duration::from_secs(u64::from(IDLE_TIMEOUT_SECONDS));
    loop {
        let next = tokio::select! {
            () = closer.closed() => return Ok(()),
            r = tokio::time::timeout(idle, next_frame(stream)) => r,
        };
        let msg = match next {
            Err(_) => {
                // Idle: a kick, not a protocol error.
                let kick = ServerMsg::Kick {
                    code: KICK_TIMEOUT,
                    text: "nothing received for too long",
                };
                if let Ok(b) = kick.encode_vec() {
                    closer.close_with(Bytes::from(b));
                }
                return Ok(());
            }
            Ok(Ok(None)) => return Ok(()),
            Ok(Err(v)) => return Err(v),
            Ok(Ok(Some(m))) => m,
        };
        let cmd = match machine.on_frame(clock.now_us(), as_frame(&msg)) {
            Err(v) => return Err(Violation::from_machine(v)),
            Ok(Action::None | Action::Join { .. }) => continue,
            Ok(Action::Input { tick, buttons }) => Command::Input {
                conn,
                tick,
                buttons: buttons.to_vec(),
            },
            Ok(Action::Ack { tick }) => {
                if tick == 0 {
                    link.wants_keyframe.store(true, Ordering::Release);
                } else {
                    link.acked.fetch_max(u64::from(tick), Ordering::AcqRel);
                }
                continue;
            }
            Ok(Action::Ping { nonce }) => {
                let tick = entry
                    .occupancy
                    .lock()
                    .map(|o| o.tick)
                    .unwrap_or_else(|e| e.into_inner().tick);
                let pong = ServerMsg::Pong {
                    nonce,
                    tick: u32::try_from(tick).unwrap_or(u32::MAX),
                };
                if let Ok(b) = pong.encode_vec() {
                    // Dropped when the queue is full: a flood of pings gets fewer pongs.
                    let _ = ctl.try_send(Bytes::from(b));
                }
                continue;
            }
        };
        if entry.tx.send(cmd).await.is_err() {
            return Ok(());
        }
    }
}

async fn write_loop(
    mut sink: SplitSink<WebSocket, Message>,
    mut snaps: watch::Receiver<SnapshotSlot>,
    mut ctl: mpsc::Receiver<Bytes>,
    closer: Closer,
    sent: Arc<AtomicU64>,
    taken: Arc<AtomicU64>,
) {
    loop {
        tokio::select! {
            biased;
            () = closer.closed() => break,
            m = ctl.recv() => match m {
                Some(b) => {
                    // Queue everything waiting, then one flush (one write for the batch).
                    let mut ok = sink.feed(Message::Binary(b)).await.is_ok();
                    while ok && let Ok(more) = ctl.try_recv() {
                        ok = sink.feed(Message::Binary(more)).await.is_ok();
                    }
                    if !ok || sink.flush().await.is_err() { break; }
                }
                None => break,
            },
            r = snaps.changed() => {
                if r.is_err() { break; }
                let slot = {
                    let guard = snaps.borrow_and_update();
                    // Stored under the slot's read lock, so the match's next replace (write
                    // lock) sees it; offers skipped over were counted by the match.
                    taken.store(guard.seq, Ordering::Release);
                    guard.clone()
                };
                // Events queued for this interval go first, then the parts; one flush.
                let mut ok = true;
                while ok && let Ok(more) = ctl.try_recv() {
                    ok = sink.feed(Message::Binary(more)).await.is_ok();
                }
                for part in slot.parts.iter() {
                    if !ok {
                        break;
                    }
                    ok = sink.feed(Message::Binary(part.clone())).await.is_ok();
                }
                ok = ok && sink.flush().await.is_ok();
                if !ok {
                    closer.close();
                } else {
                    sent.store(slot.tick, Ordering::Release);
                }
            }
        }
    }
    if let Some(last) = closer.take_last() {
        // Kick and Error start with type, then the u16 code.
        let code = u16::from_le_bytes([
            last.get(1).copied().unwrap_or(0),
            last.get(2).copied().unwrap_or(0),
        ]);
        let _ = sink.send(Message::Binary(last)).await;
        let _ = sink.send(Message::Close(Some(close_frame(code)))).await;
    }
    let _ = sink.close().await;
}
