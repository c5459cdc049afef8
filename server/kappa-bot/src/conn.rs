//! A bot's connection to the server over either transport (SPEC §1, §1.1), as whole protocol
//! messages: WebSocket (`/ws/{id}`) or WebTransport (`/wt/{id}` on the port `/api/transport`
//! names, the certificate pinned by the hash it publishes).
//!
//! Over WebTransport the `Join` goes on the control stream (length-prefixed frames) and every
//! later message as a datagram; the server's control messages come on the stream, its
//! snapshots (mostly) as datagrams.

use std::net::SocketAddr;
use std::time::Duration;

use bytes::Bytes;
use futures_util::{SinkExt, StreamExt};
use kappa_proto::consts::MAX_SERVER_MESSAGE_BYTES;
use kappa_proto::framing::{FrameReader, encode_frame};
use tokio_tungstenite::tungstenite::Message;
use wtransport::tls::Sha256Digest;
use wtransport::{ClientConfig, Connection, Endpoint, RecvStream, SendStream};

use crate::client::{BotConfig, ConnectError, Ws};

/// Which transport a bot uses (`--transport ws|wt`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Transport {
    /// WebSocket over TCP.
    #[default]
    Ws,
    /// WebTransport over HTTP/3 (QUIC, UDP).
    Wt,
}

impl std::str::FromStr for Transport {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ws" => Ok(Self::Ws),
            "wt" => Ok(Self::Wt),
            _ => Err(format!("transport must be ws or wt, not {s:?}")),
        }
    }
}

impl Transport {
    /// `ws` or `wt`.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::Ws => "ws",
            Self::Wt => "wt",
        }
    }
}

/// One open connection.
pub enum Conn {
    /// WebSocket.
    Ws(Box<Ws>),
    /// WebTransport.
    Wt(Box<WtConn>),
}

/// A WebTransport session: its control stream and the datagrams.
pub struct WtConn {
    conn: Connection,
    send: SendStream,
    recv: RecvStream,
    reader: FrameReader,
    buf: Box<[u8]>,
    /// Kept alive with the connection.
    _endpoint: Endpoint<wtransport::endpoint::endpoint_side::Client>,
    /// Snapshot parts that came as datagrams, and on the stream.
    pub datagrams_in: u64,
}

fn transport(e: impl std::fmt::Display) -> ConnectError {
    ConnectError::Transport(e.to_string())
}

/// Percent-encode a query value (names may hold spaces and any UTF-8).
fn encode_query(v: &str) -> String {
    v.bytes().fold(String::new(), |mut s, b| {
        if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
            s.push(char::from(b));
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
        s
    })
}

/// Parse 64 hex digits.
fn digest(hex: &str) -> Option<Sha256Digest> {
    let mut out = [0u8; 32];
    if hex.len() != 64 {
        return None;
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = u8::from_str_radix(hex.get(2 * i..2 * i + 2)?, 16).ok()?;
    }
    Some(Sha256Digest::new(out))
}

impl Conn {
    /// Open the connection `config` asks for (not yet joined).
    ///
    /// # Errors
    /// [`ConnectError::Http`] for a refused upgrade or session (its status), else a transport
    /// failure.
    pub async fn open(config: &BotConfig) -> Result<Self, ConnectError> {
        match config.transport {
            Transport::Ws => open_ws(config).await,
            Transport::Wt => open_wt(config).await.map(|c| Self::Wt(Box::new(c))),
        }
    }

    /// Send one message; `reliable` puts it on the WebTransport control stream (the `Join`),
    /// else it goes as a datagram. `false` when the connection is gone.
    pub async fn send(&mut self, msg: Vec<u8>, reliable: bool) -> bool {
        match self {
            Self::Ws(ws) => ws.send(Message::Binary(msg.into())).await.is_ok(),
            Self::Wt(wt) if reliable => {
                let mut framed = Vec::with_capacity(msg.len() + 2);
                encode_frame(&msg, &mut framed).is_ok() && wt.send.write_all(&framed).await.is_ok()
            }
            Self::Wt(wt) => wt.conn.send_datagram(msg).is_ok(),
        }
    }

    /// The next server message; `None` when the connection closed or broke.
    pub async fn next(&mut self) -> Option<Bytes> {
        match self {
            Self::Ws(ws) => loop {
                match ws.next().await {
                    Some(Ok(Message::Binary(b))) => return Some(b),
                    Some(Ok(Message::Close(_)) | Err(_)) | None => return None,
                    Some(Ok(_)) => {}
                }
            },
            Self::Wt(wt) => wt.next().await,
        }
    }

    /// Close politely, within `limit`.
    pub async fn close(&mut self, limit: Duration) {
        match self {
            Self::Ws(ws) => {
                let _ = tokio::time::timeout(limit, Ws::close(&mut **ws, None)).await;
            }
            Self::Wt(wt) => {
                let _ = tokio::time::timeout(limit, wt.send.finish()).await;
                wt.conn.close(0u32.into(), b"");
            }
        }
    }

    /// Snapshot datagrams received (WebTransport; 0 over WebSocket).
    #[must_use]
    pub fn datagrams_in(&self) -> u64 {
        match self {
            Self::Ws(_) => 0,
            Self::Wt(wt) => wt.datagrams_in,
        }
    }
}

impl WtConn {
    async fn next(&mut self) -> Option<Bytes> {
        loop {
            match self.reader.next_frame() {
                Ok(Some(f)) => return Some(Bytes::copy_from_slice(f)),
                Ok(None) => {}
                Err(_) => return None,
            }
            tokio::select! {
                d = self.conn.receive_datagram() => {
                    let d = d.ok()?;
                    self.datagrams_in += 1;
                    return Some(d.payload());
                }
                r = self.recv.read(&mut self.buf) => match r {
                    Ok(Some(n)) => self.reader.push(&self.buf[..n]),
                    Ok(None) | Err(_) => return None,
                },
            }
        }
    }
}

async fn open_ws(config: &BotConfig) -> Result<Conn, ConnectError> {
    use tokio_tungstenite::tungstenite::Error as WsError;
    // TCP_NODELAY, as a browser's WebSocket has: inputs are small writes at 60 Hz (with Nagle on,
    // snapshots came in bursts once the round trip passed 33 ms).
    match tokio_tungstenite::connect_async_with_config(config.ws_url(), None, true).await {
        Ok((ws, _)) => Ok(Conn::Ws(Box::new(ws))),
        Err(WsError::Http(resp)) => {
            let body = resp
                .body()
                .as_ref()
                .map(|b| String::from_utf8_lossy(b).into_owned())
                .unwrap_or_default();
            Err(ConnectError::Http(resp.status().as_u16(), body))
        }
        Err(e) => Err(transport(e)),
    }
}

/// What `GET /api/transport` says of WebTransport.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase")]
struct WtInfo {
    port: u16,
    path: String,
    certificate_hashes: Vec<String>,
}

async fn open_wt(config: &BotConfig) -> Result<WtConn, ConnectError> {
    let info: serde_json::Value = reqwest::get(format!("{}/api/transport", config.server))
        .await
        .map_err(transport)?
        .json()
        .await
        .map_err(transport)?;
    let info: WtInfo = serde_json::from_value(info["webtransport"].clone())
        .map_err(|_| ConnectError::Transport("the server offers no WebTransport".into()))?;
    let host = config
        .server
        .split_once("://")
        .map_or(config.server.as_str(), |(_, rest)| rest);
    let host = host.split('/').next().unwrap_or(host);
    // `host:port` or `[v6]:port`: the name without the HTTP port.
    let name = match host.rsplit_once(':') {
        Some((h, p)) if p.bytes().all(|b| b.is_ascii_digit()) => h,
        _ => host,
    };
    let remote: SocketAddr = tokio::net::lookup_host(format!(
        "{}:{}",
        name.trim_start_matches('[').trim_end_matches(']'),
        info.port
    ))
    .await
    .map_err(transport)?
    .next()
    .ok_or_else(|| ConnectError::Transport(format!("{name} does not resolve")))?;
    let local = match remote {
        SocketAddr::V4(_) => SocketAddr::from(([0, 0, 0, 0], 0)),
        SocketAddr::V6(_) => SocketAddr::from(([0u16; 8], 0)),
    };
    let builder = ClientConfig::builder().with_bind_address(local);
    let hashes: Vec<Sha256Digest> = info
        .certificate_hashes
        .iter()
        .filter_map(|h| digest(h))
        .collect();
    let client = if hashes.is_empty() {
        builder.with_native_certs().build()
    } else {
        builder.with_server_certificate_hashes(hashes).build()
    };
    let endpoint = Endpoint::client(client).map_err(transport)?;
    let role = match config.role {
        kappa_proto::msg::Role::Player => "player",
        kappa_proto::msg::Role::Spectator => "spectator",
    };
    let url = format!(
        "https://{name}:{}{}/{}?role={role}&name={}",
        info.port,
        info.path,
        encode_query(&config.match_id),
        encode_query(&config.name)
    );
    let conn = endpoint.connect(&url).await.map_err(|e| {
        let text = e.to_string();
        // The CONNECT refused with a status (404 unknown match, 429 full or shutting down).
        match text.split_whitespace().find_map(|w| w.parse::<u16>().ok()) {
            Some(code) if (400..600).contains(&code) => ConnectError::Http(code, text),
            _ => ConnectError::Transport(text),
        }
    })?;
    let (send, recv) = conn
        .open_bi()
        .await
        .map_err(transport)?
        .await
        .map_err(transport)?;
    Ok(WtConn {
        conn,
        send,
        recv,
        reader: FrameReader::new(MAX_SERVER_MESSAGE_BYTES),
        buf: vec![0; 4096].into_boxed_slice(),
        _endpoint: endpoint,
        datagrams_in: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_values_and_hashes_parse() {
        assert_eq!(encode_query("a b/é"), "a%20b%2F%C3%A9");
        assert!(digest(&"ab".repeat(32)).is_some());
        assert!(digest("abc").is_none());
        assert_eq!("wt".parse(), Ok(Transport::Wt));
        assert!("udp".parse::<Transport>().is_err());
    }
}
