//! WebTransport over HTTP/3 (`--wt-listen`, SPEC §1.1): the listener and the session's halves.
//!
//! - [`WtListener`]: the QUIC endpoint and the certificate hash it publishes.
//! - [`serve`]: accepts sessions on `/wt/{match}?role=…&name=…` (as the WebSocket URL) until
//!   shutdown, with the WebSocket upgrade's checks: shutdown, origin, unknown match, the
//!   connection limit and the per-client session cap.
//! - [`WtIn`] / [`WtOut`]: the client opens one bidirectional stream for control messages in
//!   length-prefixed frames (`kappa_proto::framing`); snapshots go as datagrams when they fit
//!   the path (`Connection::max_datagram_size`), else on the stream; the client's `Input`, `Ack`
//!   and `Ping` may come either way.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use axum::http::{HeaderMap, HeaderValue, Uri, header};
use bytes::Bytes;
use kappa_proto::consts::{ERR_BAD_MESSAGE, ERR_OVERSIZE, MAX_CLIENT_MESSAGE_BYTES};
use kappa_proto::framing::{FrameReader, encode_frame};
use kappa_proto::msg::Role;
use tracing::{debug, info, warn};
use wtransport::endpoint::endpoint_side::Server;
use wtransport::endpoint::{IncomingSession, SessionRequest};
use wtransport::{Connection, Endpoint, RecvStream, SendStream, ServerConfig, VarInt};

use super::cert::WtIdentity;
use super::{Inbound, Incoming, Kind, Outbound, Violation};
use crate::edge::client_ip::client_key;
use crate::edge::{Limit, Refusal};
use crate::{AppState, WsQuery, session};

/// How long the client may take to open its control stream after the session is accepted.
const STREAM_OPEN_TIMEOUT: Duration = Duration::from_secs(5);
/// How long the last message (`Kick`, `Error`) may take to be acknowledged before the
/// connection is closed anyway.
const FINISH_TIMEOUT: Duration = Duration::from_secs(2);
/// QUIC keep-alive: under the idle timeout, so a quiet but live client is not dropped.
const KEEP_ALIVE: Duration = Duration::from_secs(3);
/// QUIC idle timeout: a client that vanished is noticed after this long.
const MAX_IDLE: Duration = Duration::from_secs(20);

/// What clients need to know to connect (`GET /api/transport`).
#[derive(Clone, Debug, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub struct WtInfo {
    /// The UDP port.
    pub port: u16,
    /// The path prefix (`/wt/{match}`).
    pub path: &'static str,
    /// SHA-256 hashes (lowercase hex) for `serverCertificateHashes`: the self-signed
    /// certificate's, empty with `--tls-cert`.
    pub certificate_hashes: Vec<String>,
}

/// The WebTransport endpoint.
pub struct WtListener {
    endpoint: Endpoint<Server>,
    addr: SocketAddr,
    pinned: Option<String>,
}

impl WtListener {
    /// Listen on `addr` (UDP) with `identity`.
    ///
    /// # Errors
    /// The UDP socket cannot be bound.
    pub fn bind(addr: SocketAddr, identity: WtIdentity) -> std::io::Result<Self> {
        let config = ServerConfig::builder()
            .with_bind_address(addr)
            .with_identity(identity.identity)
            .keep_alive_interval(Some(KEEP_ALIVE))
            .max_idle_timeout(Some(MAX_IDLE))
            .map_err(std::io::Error::other)?
            .build();
        let endpoint = Endpoint::server(config)?;
        let addr = endpoint.local_addr()?;
        Ok(Self {
            endpoint,
            addr,
            pinned: identity.pinned_hash,
        })
    }

    /// The bound address.
    #[must_use]
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// What clients need to connect.
    #[must_use]
    pub fn info(&self) -> WtInfo {
        WtInfo {
            port: self.addr.port(),
            path: "/wt",
            certificate_hashes: self.pinned.iter().cloned().collect(),
        }
    }
}

/// Accept sessions until shutdown starts; each session runs as its own task and holds a place
/// of the connection limit until it closed (so `run`'s drain waits for it).
pub async fn serve(listener: WtListener, state: AppState) {
    info!(addr = %listener.addr, "WebTransport listening");
    loop {
        let incoming = tokio::select! {
            () = state.shutdown.cancelled() => break,
            i = listener.endpoint.accept() => i,
        };
        let st = state.clone();
        tokio::spawn(async move {
            let client = client_key(incoming.remote_address().ip());
            let timeout = st.config.edge.join_timeout;
            match tokio::time::timeout(timeout, accept(st.clone(), incoming)).await {
                Ok(Ok(())) => {}
                Ok(Err(e)) => debug!(%client, error = %e, "WebTransport session not opened"),
                Err(_) => debug!(%client, "WebTransport handshake timed out"),
            }
        });
    }
    info!("WebTransport: no new sessions");
}

/// Parse `/wt/{id}?role=…&name=…`.
fn parse_path(path: &str) -> Option<(String, WsQuery)> {
    let uri: Uri = path.parse().ok()?;
    let id = uri.path().strip_prefix("/wt/")?;
    if id.is_empty() || id.contains('/') {
        return None;
    }
    let q = axum::extract::Query::<WsQuery>::try_from_uri(&uri).ok()?.0;
    Some((id.to_owned(), q))
}

/// The handshake of one session, then the session itself.
async fn accept(state: AppState, incoming: IncomingSession) -> Result<(), String> {
    let request: SessionRequest = incoming.await.map_err(|e| e.to_string())?;
    let client = client_key(request.remote_address().ip());
    if state.shutdown.is_cancelled() {
        request.too_many_requests().await;
        return Ok(());
    }
    let mut headers = HeaderMap::new();
    if let Some(o) = request.origin().and_then(|o| HeaderValue::from_str(o).ok()) {
        headers.insert(header::ORIGIN, o);
    }
    if let Ok(h) = HeaderValue::from_str(request.authority()) {
        headers.insert(header::HOST, h);
    }
    if !state.config.edge.allowed_origins.allows(&headers) {
        let r = Refusal {
            limit: Limit::Origin,
            retry_after: None,
        };
        state.clients.refused(client, r, Instant::now());
        request.forbidden().await;
        return Ok(());
    }
    let Some((id, q)) = parse_path(request.path()) else {
        request.not_found().await;
        return Ok(());
    };
    let Some(entry) = state.registry.get(&id) else {
        request.not_found().await;
        return Ok(());
    };
    let role = match q.role.as_deref() {
        None => None,
        Some("player") => Some(Role::Player),
        Some("spectator") => Some(Role::Spectator),
        Some(_) => {
            request.forbidden().await;
            return Ok(());
        }
    };
    if q.name
        .as_ref()
        .is_some_and(|n| n.len() > kappa_proto::consts::MAX_NAME_BYTES)
    {
        request.forbidden().await;
        return Ok(());
    }
    let Ok(permit) = state.connections.clone().try_acquire_owned() else {
        let before = state.metrics.connections_refused.inc();
        if before.is_multiple_of(1000) {
            warn!(
                refused_total = before + 1,
                "connection limit reached (WebTransport)"
            );
        }
        request.too_many_requests().await;
        return Ok(());
    };
    let slot = match state.clients.websocket(client, Instant::now()) {
        Ok(s) => s,
        Err(r) => {
            state.clients.refused(client, r, Instant::now());
            request.too_many_requests().await;
            return Ok(());
        }
    };
    let conn = request.accept().await.map_err(|e| e.to_string())?;
    entry.touched.store(true, Ordering::Relaxed);
    entry.session_opened();
    if entry.host != Some(client) {
        entry.claimed.store(true, Ordering::Relaxed);
    }
    let (send, recv) = match tokio::time::timeout(STREAM_OPEN_TIMEOUT, conn.accept_bi()).await {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => return Err(format!("no control stream: {e}")),
        Err(_) => {
            conn.close(
                VarInt::from_u32(u32::from(kappa_proto::consts::ERR_JOIN_EXPECTED)),
                b"",
            );
            return Err("no control stream in time".into());
        }
    };
    let halves = halves(conn, send, recv);
    let requested = session::Requested { role, name: q.name };
    let metrics = state.metrics.clone();
    let join_timeout = state.config.edge.join_timeout;
    // The handshake's timeout does not bound the session: it runs on its own task.
    tokio::spawn(async move {
        session::run(
            halves,
            Kind::Wt,
            entry,
            requested,
            metrics,
            join_timeout,
            permit,
        )
        .await;
        drop(slot);
    });
    Ok(())
}

/// The session's halves of an accepted connection and its control stream.
#[must_use]
pub fn halves(conn: Connection, send: SendStream, recv: RecvStream) -> (WtIn, WtOut) {
    let conn = Arc::new(conn);
    (
        WtIn {
            conn: conn.clone(),
            recv,
            reader: FrameReader::new(MAX_CLIENT_MESSAGE_BYTES),
            buf: vec![0; 4096].into_boxed_slice(),
            ended: false,
        },
        WtOut {
            conn,
            send,
            queued: Vec::new(),
        },
    )
}

/// The reading half: frames of the control stream and datagrams, as they come.
pub struct WtIn {
    conn: Arc<Connection>,
    recv: RecvStream,
    reader: FrameReader,
    buf: Box<[u8]>,
    /// The client finished its stream: only datagrams may follow.
    ended: bool,
}

impl WtIn {
    fn frame(&mut self) -> Result<Option<Incoming>, Violation> {
        match self.reader.next_frame() {
            Ok(Some(f)) => Ok(Some(Incoming::Binary(Bytes::copy_from_slice(f)))),
            Ok(None) => Ok(None),
            Err(kappa_proto::DecodeError::Oversize) => Err(Violation::new(
                ERR_OVERSIZE,
                "stream frame longer than MAX_CLIENT_MESSAGE_BYTES",
            )),
            Err(e) => Err(Violation::new(
                ERR_BAD_MESSAGE,
                format!("stream frame: {e}"),
            )),
        }
    }
}

impl Inbound for WtIn {
    async fn next(&mut self) -> Result<Option<Incoming>, Violation> {
        loop {
            if let Some(m) = self.frame()? {
                return Ok(Some(m));
            }
            tokio::select! {
                d = self.conn.receive_datagram() => {
                    let Ok(d) = d else { return Ok(None) };
                    let payload = d.payload();
                    if payload.len() > MAX_CLIENT_MESSAGE_BYTES {
                        return Err(Violation::new(
                            ERR_OVERSIZE,
                            "datagram longer than MAX_CLIENT_MESSAGE_BYTES",
                        ));
                    }
                    return Ok(Some(Incoming::Binary(payload)));
                }
                r = self.recv.read(&mut self.buf), if !self.ended => match r {
                    Ok(Some(n)) => self.reader.push(&self.buf[..n]),
                    // The client closed its stream: datagrams alone cannot rejoin or leave
                    // cleanly, so this ends the session.
                    Ok(None) | Err(_) => {
                        self.ended = true;
                        return Ok(None);
                    }
                },
            }
        }
    }
}

/// The writing half: control frames collected until the flush, snapshots as datagrams.
pub struct WtOut {
    conn: Arc<Connection>,
    send: SendStream,
    /// Frames for the control stream not yet written.
    queued: Vec<u8>,
}

impl Outbound for WtOut {
    async fn control(&mut self, msg: Bytes) -> bool {
        encode_frame(&msg, &mut self.queued).is_ok()
    }

    async fn snapshot(&mut self, part: Bytes) -> bool {
        let fits = self
            .conn
            .max_datagram_size()
            .is_some_and(|max| part.len() <= max);
        if !fits {
            // Larger than the path allows now (a keyframe's 1200-byte part on a path whose
            // MTU is still the QUIC minimum): it goes reliably instead.
            return encode_frame(&part, &mut self.queued).is_ok();
        }
        // Queued in QUIC's datagram buffer; when that is full the oldest are dropped, which
        // is what a late snapshot deserves.
        self.conn.send_datagram(part).is_ok()
    }

    async fn flush(&mut self) -> bool {
        if self.queued.is_empty() {
            return true;
        }
        let ok = self.send.write_all(&self.queued).await.is_ok();
        self.queued.clear();
        ok
    }

    async fn finish(mut self, last: Option<(Bytes, u16)>) {
        let code = last.as_ref().map_or(0, |(_, c)| *c);
        if let Some((msg, _)) = last {
            let _ = encode_frame(&msg, &mut self.queued);
        }
        let _ = tokio::time::timeout(FINISH_TIMEOUT, async {
            if self.flush().await {
                // Returns once the client acknowledged everything written.
                let _ = self.send.finish().await;
                // Acknowledged is not yet read: closing now could discard it at the client,
                // which closes itself once it has read the last message.
                let _ = self.conn.closed().await;
            }
        })
        .await;
        self.conn.close(VarInt::from_u32(u32::from(code)), b"");
    }
}

#[cfg(test)]
mod tests {
    use super::parse_path;

    #[test]
    fn the_path_names_the_match_role_and_name() {
        let (id, q) = parse_path("/wt/abc123?role=player&name=Ada%20L").expect("parses");
        assert_eq!(id, "abc123");
        assert_eq!(q.role.as_deref(), Some("player"));
        assert_eq!(q.name.as_deref(), Some("Ada L"));
        assert!(parse_path("/ws/abc").is_none());
        assert!(parse_path("/wt/").is_none());
        assert!(parse_path("/wt/a/b").is_none());
    }
}
