//! The raw clients' wire, cheap enough that one core of clients can load one core of server:
//! WebSocket frames parsed and written by hand on the TCP stream after a normal handshake, the
//! WebTransport session of SPEC §1.1 over client endpoints (UDP sockets) shared by
//! [`SESSIONS_PER_ENDPOINT`] sessions each, snapshot headers read without decoding the tables (SPEC §4.3), and the parts of a
//! snapshot put back together (§4.4) so that only a whole snapshot is counted and acknowledged.

use std::net::SocketAddr;

use bytes::Bytes;
use futures_util::SinkExt;
use kappa_proto::consts::{MAX_SERVER_MESSAGE_BYTES, MSG_ACK, MSG_PING, MSG_SNAPSHOT, MSG_WELCOME};
use kappa_proto::framing::{FrameReader, encode_frame};
use tokio::io::AsyncReadExt;
use tokio::net::TcpStream;
use tokio_tungstenite::MaybeTlsStream;
use tokio_tungstenite::tungstenite::Message;
use wtransport::endpoint::endpoint_side::Client;
use wtransport::tls::Sha256Digest;
use wtransport::{ClientConfig, Connection, Endpoint, RecvStream, SendStream};

/// Any fixed mask: the server unmasks whatever key it is given.
const MASK: [u8; 4] = [0x5a, 0xc3, 0x19, 0x7e];

/// Append a masked WebSocket binary frame holding one client message (≤ 125 bytes).
pub(crate) fn ws_frame(out: &mut Vec<u8>, msg: &[u8]) {
    debug_assert!(msg.len() <= 125, "client messages here are short");
    out.push(0x82);
    out.push(0x80 | msg.len() as u8);
    out.extend_from_slice(&MASK);
    out.extend(msg.iter().enumerate().map(|(i, b)| b ^ MASK[i % 4]));
}

/// A client's `Ack` of snapshot tick `tick`.
pub(crate) fn ack_msg(tick: u32) -> [u8; 5] {
    let mut m = [MSG_ACK, 0, 0, 0, 0];
    m[1..5].copy_from_slice(&tick.to_le_bytes());
    m
}

/// A client's `Ping` carrying `nonce`.
pub(crate) fn ping_msg(nonce: u32) -> [u8; 5] {
    let mut m = [MSG_PING, 0, 0, 0, 0];
    m[1..5].copy_from_slice(&nonce.to_le_bytes());
    m
}

/// Open `url` (TCP_NODELAY, as a browser), send `join`, and hand back the bare TCP stream:
/// from here on frames are read and written by hand.
pub(crate) async fn ws_connect(url: &str, join: &[u8]) -> Option<TcpStream> {
    let (mut ws, _) = tokio_tungstenite::connect_async_with_config(url, None, true)
        .await
        .ok()?;
    ws.send(Message::Binary(join.to_vec().into())).await.ok()?;
    match ws.into_inner() {
        MaybeTlsStream::Plain(tcp) => Some(tcp),
        _ => None,
    }
}

/// The server's WebSocket frames (unmasked: `[FIN|op] [len] ([ext len]) payload`) as they
/// arrive on the TCP stream.
pub(crate) struct WsReader {
    buf: Vec<u8>,
    have: usize,
}

impl WsReader {
    pub(crate) fn new() -> Self {
        Self {
            buf: vec![0; 64 * 1024],
            have: 0,
        }
    }

    /// Read what the stream has; the bytes read, or `None` when it closed or broke.
    pub(crate) async fn read(&mut self, rx: &mut tokio::net::tcp::OwnedReadHalf) -> Option<usize> {
        match rx.read(&mut self.buf[self.have..]).await {
            Ok(0) | Err(_) => None,
            Ok(n) => {
                self.have += n;
                Some(n)
            }
        }
    }

    /// Hand every complete binary frame's payload to `f`, keep the rest for the next read.
    pub(crate) fn frames(&mut self, mut f: impl FnMut(&[u8])) {
        let (buf, have) = (&self.buf, self.have);
        let mut at = 0;
        while have - at >= 2 {
            let opcode = buf[at] & 0x0f;
            let (hdr, len) = match buf[at + 1] & 0x7f {
                126 if have - at >= 4 => (
                    4,
                    usize::from(u16::from_be_bytes([buf[at + 2], buf[at + 3]])),
                ),
                // Server messages are at most 1200 bytes: never a 64-bit length.
                126 | 127 => break,
                n => (2, usize::from(n)),
            };
            if have - at < hdr + len {
                break;
            }
            if opcode == 2 {
                f(&buf[at + hdr..at + hdr + len]);
            }
            at += hdr + len;
        }
        self.buf.copy_within(at..have, 0);
        self.have -= at;
    }
}

/// The header fields of a snapshot part the clients need (SPEC §4.3).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SnapHead {
    pub(crate) tick: u32,
    pub(crate) keyframe: bool,
    /// Bit 1 of `flags`: more parts follow.
    pub(crate) more: bool,
    pub(crate) part: u8,
    /// The newest input tick applied for the receiver's ship.
    pub(crate) input_ack: u32,
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

impl SnapHead {
    /// The header of `msg` when it is a snapshot part.
    pub(crate) fn parse(msg: &[u8]) -> Option<Self> {
        if msg.first() != Some(&MSG_SNAPSHOT) {
            return None;
        }
        let flags = *msg.get(9)?;
        // tick, baseline, flags, part, [hash], table_crc, input_ack.
        let crc_at = if flags & 1 != 0 { 19 } else { 11 };
        let head = Self {
            tick: u32_at(msg, 1)?,
            keyframe: u32_at(msg, 5)? == kappa_proto::consts::KEYFRAME_BASELINE,
            more: flags & 2 != 0,
            part: *msg.get(10)?,
            input_ack: u32_at(msg, crc_at + 4)?,
        };
        // A debug build (the benches' smoke runs) checks the reading against the real decoder.
        #[cfg(debug_assertions)]
        if let Ok(kappa_proto::msg::ServerMsg::Snapshot(s)) =
            kappa_proto::msg::ServerMsg::decode(msg)
        {
            let h = s.header;
            assert_eq!(
                (h.tick, h.is_keyframe(), h.more_parts, h.part, h.input_ack),
                (
                    head.tick,
                    head.keyframe,
                    head.more,
                    head.part,
                    head.input_ack
                ),
                "snapshot header read by hand"
            );
        }
        Some(head)
    }
}

/// The server tick a `Welcome` carries (SPEC §4.1: after version, role, slot and token).
pub(crate) fn welcome_tick(msg: &[u8]) -> Option<u32> {
    (msg.first() == Some(&MSG_WELCOME))
        .then(|| u32_at(msg, 21))
        .flatten()
}

/// The parts of the newest snapshot seen: complete once the last part (no "more" flag) and
/// every part before it arrived. Parts of an older snapshot (reordered datagrams) are ignored,
/// as the browser's assembler drops them.
#[derive(Default)]
pub(crate) struct Parts {
    tick: Option<u32>,
    seen: u64,
    last: Option<u8>,
    /// Counted already: a repeat of any of its parts is not counted again.
    done: bool,
}

impl Parts {
    /// Add a part; `true` when it completed its snapshot.
    pub(crate) fn push(&mut self, h: &SnapHead) -> bool {
        if h.part >= 64 || self.tick.is_some_and(|t| h.tick < t) {
            return false;
        }
        if self.tick != Some(h.tick) {
            *self = Self {
                tick: Some(h.tick),
                ..Self::default()
            };
        }
        if self.done {
            return false;
        }
        self.seen |= 1 << h.part;
        if !h.more {
            self.last = Some(h.part);
        }
        match self.last {
            Some(last) if self.seen == (u64::MAX >> (63 - u32::from(last))) => {
                self.done = true;
                true
            }
            _ => false,
        }
    }
}

/// A client endpoint (one UDP socket) pinning the server's self-signed certificate.
pub(crate) fn wt_endpoint(cert_hash: [u8; 32]) -> Endpoint<Client> {
    let config = ClientConfig::builder()
        .with_bind_address(SocketAddr::from(([127, 0, 0, 1], 0)))
        .with_server_certificate_hashes([Sha256Digest::new(cert_hash)])
        .build();
    Endpoint::client(config).expect("client endpoint")
}

/// WebTransport sessions per client endpoint (per UDP socket). One endpoint for every session
/// would be cheapest, but then a short stall of the clients' thread overflows that one socket's
/// receive buffer (the kernel's default, about 208 KiB) and the kernel drops datagrams that the
/// server did send; a socket per 32 sessions spreads them (each endpoint's driver is one more
/// task, a small cost).
pub(crate) const SESSIONS_PER_ENDPOINT: usize = 32;

/// The client endpoints of a bench: session `i` goes through endpoint `i / SESSIONS_PER_ENDPOINT`.
pub(crate) struct Endpoints {
    cert_hash: [u8; 32],
    all: Vec<std::sync::Arc<Endpoint<Client>>>,
}

impl Endpoints {
    pub(crate) fn new(cert_hash: [u8; 32]) -> Self {
        Self {
            cert_hash,
            all: Vec::new(),
        }
    }

    /// The endpoint for session `i`.
    pub(crate) fn get(&mut self, i: usize) -> std::sync::Arc<Endpoint<Client>> {
        let k = i / SESSIONS_PER_ENDPOINT;
        while self.all.len() <= k {
            self.all
                .push(std::sync::Arc::new(wt_endpoint(self.cert_hash)));
        }
        self.all[k].clone()
    }

    /// Their local UDP ports.
    pub(crate) fn ports(&self) -> Vec<u16> {
        self.all
            .iter()
            .filter_map(|e| e.local_addr().ok().map(|a| a.port()))
            .collect()
    }
}

/// A WebTransport session after its `Join`: datagrams and the control stream.
pub(crate) struct WtSession {
    pub(crate) conn: Connection,
    /// Kept open: the client ending its stream ends the session (SPEC §1.1).
    pub(crate) _send: SendStream,
    pub(crate) recv: RecvStream,
    pub(crate) control: FrameReader,
    pub(crate) buf: Box<[u8]>,
}

/// Open a session on `url` (`https://127.0.0.1:PORT/wt/{id}?role=…&name=…`) through `endpoint`
/// and send `join` on its control stream.
/// On failure, what failed (for the bench to print).
pub(crate) async fn wt_connect(
    endpoint: &Endpoint<Client>,
    url: &str,
    join: &[u8],
) -> Result<WtSession, String> {
    let conn = endpoint
        .connect(url)
        .await
        .map_err(|e| format!("connect: {e}"))?;
    let (mut send, recv) = conn
        .open_bi()
        .await
        .map_err(|e| format!("open stream: {e}"))?
        .await
        .map_err(|e| format!("open stream: {e}"))?;
    let mut framed = Vec::with_capacity(join.len() + 2);
    encode_frame(join, &mut framed).map_err(|e| e.to_string())?;
    send.write_all(&framed)
        .await
        .map_err(|e| format!("Join: {e}"))?;
    Ok(WtSession {
        conn,
        _send: send,
        recv,
        control: FrameReader::new(MAX_SERVER_MESSAGE_BYTES),
        buf: vec![0; 4096].into_boxed_slice(),
    })
}

/// [`wt_connect`], tried up to `tries` times: on a loaded machine the server may drop a
/// handshake that took longer than its join timeout.
pub(crate) async fn wt_connect_retrying(
    endpoint: &Endpoint<Client>,
    url: &str,
    join: &[u8],
    tries: u32,
) -> Result<WtSession, String> {
    let mut last = String::new();
    for _ in 0..tries.max(1) {
        match wt_connect(endpoint, url, join).await {
            Ok(s) => return Ok(s),
            Err(e) => last = e,
        }
    }
    Err(format!("{last} ({tries} tries)"))
}

/// One thing a WebTransport session received.
pub(crate) enum WtIn {
    /// A datagram (a snapshot part).
    Datagram(Bytes),
    /// Bytes of the control stream, now in [`WtSession::control`].
    Stream,
}

impl WtSession {
    /// Wait for a datagram or control-stream bytes; `None` when the session ended.
    pub(crate) async fn next(&mut self) -> Option<WtIn> {
        tokio::select! {
            d = self.conn.receive_datagram() => Some(WtIn::Datagram(d.ok()?.payload())),
            r = self.recv.read(&mut self.buf) => {
                let n = r.ok()??;
                self.control.push(&self.buf[..n]);
                Some(WtIn::Stream)
            }
        }
    }

    /// Hand every complete control frame to `f`; `false` on a broken frame.
    pub(crate) fn frames(&mut self, mut f: impl FnMut(&[u8])) -> bool {
        loop {
            match self.control.next_frame() {
                Ok(Some(m)) => f(m),
                Ok(None) => return true,
                Err(_) => return false,
            }
        }
    }
}
