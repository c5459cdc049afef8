//! Test support: a real server on 127.0.0.1:0 and a protocol client over tokio-tungstenite.
#![allow(dead_code, unreachable_pub, missing_docs)]

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use kappa_net::{Assembler, Table};
use kappa_proto::consts::{PROTOCOL_VERSION, TOKEN_BYTES};
use kappa_proto::msg::{ClientMsg, Role, ServerMsg, Token};
use kappa_server::config::ServerConfig;
use kappa_server::{AppState, Created, Shared};
use tokio::net::TcpStream;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

pub struct TestServer {
    pub addr: SocketAddr,
    /// The WebTransport listener (UDP), when started with [`TestServer::start_with_wt`].
    pub wt: Option<SocketAddr>,
    pub state: AppState,
    pub data_dir: PathBuf,
    stop: Option<oneshot::Sender<()>>,
    handle: Option<JoinHandle<anyhow::Result<()>>>,
}

impl TestServer {
    pub async fn start(tune: impl FnOnce(&mut ServerConfig)) -> Self {
        Self::start_inner(tune, false).await
    }

    /// As [`TestServer::start`], also listening for WebTransport on 127.0.0.1 (UDP, a free
    /// port) with a fresh self-signed certificate.
    pub async fn start_with_wt(tune: impl FnOnce(&mut ServerConfig)) -> Self {
        Self::start_inner(tune, true).await
    }

    async fn start_inner(tune: impl FnOnce(&mut ServerConfig), wt: bool) -> Self {
        let data_dir = std::env::temp_dir().join(format!(
            "kappa-test-{}-{}",
            std::process::id(),
            u64::from_le_bytes(kappa_server::random::random_bytes::<8>())
        ));
        let mut config = ServerConfig {
            data_dir: data_dir.clone(),
            ..ServerConfig::default()
        };
        tune(&mut config);
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
            .await
            .expect("bind");
        let addr = listener.local_addr().expect("addr");
        let state = Shared::new(config);
        let (tx, rx) = oneshot::channel::<()>();
        let wt = wt.then(|| {
            use kappa_server::transport::{cert, wt::WtListener};
            let id = cert::self_signed(&[]).expect("certificate");
            WtListener::bind(SocketAddr::from(([127, 0, 0, 1], 0)), id).expect("bind UDP")
        });
        let wt_addr = wt.as_ref().map(|w| w.local_addr());
        if let Some(w) = &wt {
            // Known at once (run_with sets it too, once it runs).
            let _ = state.webtransport.set(w.info());
        }
        let handle = tokio::spawn(kappa_server::run_with(
            listener,
            wt,
            state.clone(),
            async move {
                let _ = rx.await;
            },
        ));
        Self {
            addr,
            wt: wt_addr,
            state,
            data_dir,
            stop: Some(tx),
            handle: Some(handle),
        }
    }

    /// Stop as on SIGTERM and wait for `run` to return.
    pub async fn stop(&mut self) -> anyhow::Result<()> {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        match self.handle.take() {
            Some(h) => tokio::time::timeout(Duration::from_secs(20), h)
                .await
                .expect("stops in time")
                .expect("joins"),
            None => Ok(()),
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.addr)
    }

    pub async fn create(&self, body: serde_json::Value) -> Created {
        let resp = reqwest::Client::new()
            .post(self.url("/api/matches"))
            .json(&body)
            .send()
            .await
            .expect("POST");
        assert_eq!(resp.status(), 201, "create: {:?}", resp.text().await);
        resp.json().await.expect("JSON")
    }
}

impl Drop for TestServer {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.data_dir);
    }
}

pub type Ws = WebSocketStream<MaybeTlsStream<TcpStream>>;

/// What a server sent that ended a session.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ended {
    Error(u16, String),
    Kick(u16, String),
    Closed,
}

pub struct Client {
    pub ws: Ws,
    pub slot: u8,
    pub token: Token,
    pub tick: u32,
    pub asm: Assembler,
    pub tables: BTreeMap<u64, Arc<Table>>,
    pub hashes: Vec<(u64, u64)>,
    pub keyframes: usize,
    /// `(tick, baseline)` of every snapshot received (part 0), in order; `None` for a keyframe.
    pub baselines: Vec<(u64, Option<u64>)>,
    pub ended: Option<Ended>,
    pub input_ack: u32,
    pub events: usize,
    /// The `tick` of each Pong received.
    pub pongs: Vec<u32>,
}

pub async fn raw(addr: SocketAddr, path: &str) -> Ws {
    let (ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}{path}"))
        .await
        .expect("upgrade");
    ws
}

pub fn join_bytes(role: Role, name: &str, token: Token) -> Vec<u8> {
    ClientMsg::Join {
        version: PROTOCOL_VERSION,
        role,
        token,
        name,
    }
    .encode_vec()
    .expect("join encodes")
}

/// Read the next binary message (skipping pings), or what ended the session.
pub async fn next_binary(ws: &mut Ws, within: Duration) -> Result<Vec<u8>, Ended> {
    loop {
        match tokio::time::timeout(within, ws.next()).await {
            Err(_) => return Err(Ended::Closed),
            Ok(None) | Ok(Some(Err(_))) => return Err(Ended::Closed),
            Ok(Some(Ok(Message::Binary(b)))) => return Ok(b.to_vec()),
            Ok(Some(Ok(Message::Close(_)))) => return Err(Ended::Closed),
            Ok(Some(Ok(_))) => continue,
        }
    }
}

/// Read until an Error/Kick or close; returns what the server said.
pub async fn expect_end(ws: &mut Ws) -> Ended {
    loop {
        match next_binary(ws, Duration::from_secs(5)).await {
            Ok(b) => match ServerMsg::decode(&b) {
                Ok(ServerMsg::Error { code, text }) => return Ended::Error(code, text.to_owned()),
                Ok(ServerMsg::Kick { code, text }) => return Ended::Kick(code, text.to_owned()),
                _ => continue,
            },
            Err(e) => return e,
        }
    }
}

impl Client {
    pub async fn connect(
        addr: SocketAddr,
        id: &str,
        role: Role,
        name: &str,
        token: Option<Token>,
    ) -> Result<Self, Ended> {
        let r = match role {
            Role::Player => "player",
            Role::Spectator => "spectator",
        };
        let mut ws = raw(addr, &format!("/ws/{id}?role={r}&name={name}")).await;
        ws.send(Message::Binary(
            join_bytes(role, name, token.unwrap_or([0; TOKEN_BYTES])).into(),
        ))
        .await
        .expect("send join");
        let first = next_binary(&mut ws, Duration::from_secs(5)).await?;
        match ServerMsg::decode(&first).expect("server message decodes") {
            ServerMsg::Welcome(w) => Ok(Self {
                ws,
                slot: w.slot,
                token: w.token,
                tick: w.tick,
                asm: Assembler::new(
                    kappa_net::surface_kind(w.surface),
                    u64::from(60 / w.snapshot_rate),
                ),
                tables: BTreeMap::new(),
                hashes: Vec::new(),
                keyframes: 0,
                baselines: Vec::new(),
                ended: None,
                input_ack: 0,
                events: 0,
                pongs: Vec::new(),
            }),
            ServerMsg::Error { code, text } => Err(Ended::Error(code, text.to_owned())),
            other => panic!("unexpected first message {other:?}"),
        }
    }

    pub async fn send(&mut self, msg: ClientMsg<'_>) {
        let _ = self
            .ws
            .send(Message::Binary(msg.encode_vec().expect("encodes").into()))
            .await;
    }

    /// Process messages for `dur`, acknowledging every completed snapshot.
    pub async fn pump(&mut self, dur: Duration) {
        let until = tokio::time::Instant::now() + dur;
        while self.ended.is_none() {
            let left = until.saturating_duration_since(tokio::time::Instant::now());
            if left.is_zero() {
                break;
            }
            match next_binary(&mut self.ws, left).await {
                Ok(b) => self.handle(&b).await,
                Err(Ended::Closed) if tokio::time::Instant::now() >= until => break,
                Err(e) => self.ended = Some(e),
            }
        }
    }

    async fn handle(&mut self, b: &[u8]) {
        match ServerMsg::decode(b).expect("server message decodes") {
            ServerMsg::Snapshot(s) => {
                self.tick = self.tick.max(s.header.tick);
                self.input_ack = s.header.input_ack;
                if let Some(h) = s.header.hash {
                    self.hashes.push((u64::from(s.header.tick), h));
                }
                if s.header.part == 0 {
                    let keyframe = s.header.is_keyframe();
                    self.keyframes += usize::from(keyframe);
                    self.baselines.push((
                        u64::from(s.header.tick),
                        (!keyframe).then_some(u64::from(s.header.baseline)),
                    ));
                }
                match self.asm.push(&s) {
                    Ok(Some(t)) => {
                        let tick = t.tick;
                        self.tables.insert(tick, t);
                        self.send(ClientMsg::Ack {
                            tick: u32::try_from(tick).expect("tick"),
                        })
                        .await;
                    }
                    Ok(None) => {}
                    Err(e) => panic!("snapshot did not apply: {e}"),
                }
            }
            ServerMsg::Error { code, text } => {
                self.ended = Some(Ended::Error(code, text.to_owned()))
            }
            ServerMsg::Kick { code, text } => self.ended = Some(Ended::Kick(code, text.to_owned())),
            ServerMsg::Events { .. } => self.events += 1,
            ServerMsg::Pong { tick, .. } => self.pongs.push(tick),
            _ => {}
        }
    }

    pub fn latest(&self) -> Option<&Arc<Table>> {
        self.tables.values().next_back()
    }
}
