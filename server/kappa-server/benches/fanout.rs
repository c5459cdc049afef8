//! Spectator fan-out: how many spectators one server core keeps at 30 Hz for one match on
//! loopback.
//!
//! Run with `make bench-fanout` (= `cargo bench -p kappa-server --bench fanout`; optional levels:
//! `-- 1000 2000 4000 8000`). The server runs on a single-threaded runtime in its own thread
//! (one core); the spectators are raw WebSocket readers on the main thread (the other core) that
//! acknowledge every snapshot as the browser does. The
//! match has 8 house bots and waves of rocks. For each level it adds spectators, lets them settle
//! for 2 s, then counts the complete snapshots each one receives in 5 s, and reads the server's
//! tick rate, tick overruns (ticks started more than one period late, then caught up) and dropped
//! snapshots. A level is "kept" when the slowest 1 % of spectators get at least 95 % of the 30 Hz
//! and the match keeps its 60 ticks per second.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use futures_util::SinkExt;
use kappa_geom::SurfaceKind;
use kappa_proto::msg::{ClientMsg, Role};
use kappa_server::config::ServerConfig;
use kappa_sim::MatchConfig;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::MaybeTlsStream;
use tokio_tungstenite::tungstenite::Message;

const SETTLE: Duration = Duration::from_secs(2);
const MEASURE: Duration = Duration::from_secs(5);
const RATE: f64 = 30.0;

fn main() {
    let levels: Vec<usize> = {
        let args: Vec<usize> = std::env::args().filter_map(|a| a.parse().ok()).collect();
        if args.is_empty() {
            vec![500, 1000, 2000, 3000, 4000, 5000, 6000, 8000]
        } else {
            args
        }
    };
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        rt.block_on(async move {
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
                .await
                .expect("bind");
            let addr = listener.local_addr().expect("addr");
            let config = ServerConfig {
                data_dir: std::env::temp_dir().join(format!("kappa-fanout-{}", std::process::id())),
                max_connections: 16_384,
                ..ServerConfig::default()
            };
            let state = kappa_server::Shared::new(config);
            let entry =
                kappa_server::spawn_match(&state, MatchConfig::new(SurfaceKind::Torus), 8, 7, 8)
                    .expect("match");
            tx.send((
                addr,
                entry.id.clone(),
                state.clone(),
                entry.occupancy.clone(),
            ))
            .expect("main thread waits");
            let _ = kappa_server::run(listener, state, std::future::pending()).await;
        });
    });
    let (addr, id, state, occupancy) = rx.recv().expect("server started");
    let tick = move || occupancy.lock().map(|o| o.tick).unwrap_or(0);
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    rt.block_on(async move {
        let join = ClientMsg::Join {
            version: kappa_proto::consts::PROTOCOL_VERSION,
            role: Role::Spectator,
            token: [0; 16],
            name: "fan",
        }
        .encode_vec()
        .expect("encodes");
        let mut counters: Vec<Arc<AtomicU64>> = Vec::new();
        let bytes = Arc::new(AtomicU64::new(0));
        println!(
            "{:>11} {:>14} {:>14} {:>14} {:>9} {:>10} {:>10} {:>12}",
            "spectators",
            "median snap/s",
            "p1 snap/s",
            "min snap/s",
            "ticks/s",
            "overruns",
            "dropped",
            "MB/s out"
        );
        for &level in &levels {
            while counters.len() < level {
                let url = format!("ws://{addr}/ws/{id}");
                let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url).await else {
                    println!("connect failed at {} spectators", counters.len());
                    return;
                };
                if ws.send(Message::Binary(join.clone().into())).await.is_err() {
                    println!("send failed at {} spectators", counters.len());
                    return;
                }
                let n = Arc::new(AtomicU64::new(0));
                counters.push(n.clone());
                let b = bytes.clone();
                // Read the raw TCP stream and count frames by their headers: the harness must
                // cost far less than the server it measures.
                let MaybeTlsStream::Plain(tcp) = ws.into_inner() else {
                    unreachable!("ws:// is plain TCP")
                };
                let (mut tcp, mut tx) = tcp.into_split();
                tokio::spawn(async move {
                    let mut buf = vec![0u8; 64 * 1024];
                    let mut acks: Vec<[u8; 11]> = Vec::new();
                    let mut have = 0usize;
                    while let Ok(r) = tcp.read(&mut buf[have..]).await {
                        if r == 0 {
                            break;
                        }
                        have += r;
                        b.fetch_add(r as u64, Ordering::Relaxed);
                        let mut at = 0;
                        // Server frames are unmasked: [FIN|op] [len] ([ext len]) payload.
                        while have - at >= 2 {
                            let len7 = usize::from(buf[at + 1] & 0x7f);
                            let (hdr, len) = match len7 {
                                126 if have - at >= 4 => (
                                    4,
                                    usize::from(u16::from_be_bytes([buf[at + 2], buf[at + 3]])),
                                ),
                                126 => break,
                                127 => (10, usize::MAX),
                                n => (2, n),
                            };
                            if len == usize::MAX || have - at < hdr + len {
                                break;
                            }
                            let payload = &buf[at + hdr..at + hdr + len];
                            // A snapshot's last part: type 0x82 and flags bit 1 ("more parts") clear.
                            if payload.first() == Some(&0x82)
                                && payload.get(9).is_some_and(|f| f & 2 == 0)
                            {
                                n.fetch_add(1, Ordering::Relaxed);
                            }
                            at += hdr + len;
                        }
                        buf.copy_within(at..have, 0);
                        have -= at;
                        for ack in acks.drain(..) {
                            if tx.write_all(&ack).await.is_err() {
                                return;
                            }
                        }
                    }
                });
                if counters.len().is_multiple_of(250) {
                    tokio::task::yield_now().await;
                }
            }
            tokio::time::sleep(SETTLE).await;
            let before: Vec<u64> = counters.iter().map(|c| c.load(Ordering::Relaxed)).collect();
            let overruns0 = state.metrics.tick_overruns.get();
            let dropped0 = state.metrics.snapshots_dropped.get();
            let bytes0 = bytes.load(Ordering::Relaxed);
            let tick0 = tick();
            tokio::time::sleep(MEASURE).await;
            let tick_rate = (tick() - tick0) as f64 / MEASURE.as_secs_f64();
            let starved: Vec<usize> = counters
                .iter()
                .zip(&before)
                .enumerate()
                .filter(|(_, (c, b))| c.load(Ordering::Relaxed) == **b)
                .map(|(i, _)| i)
                .collect();
            if !starved.is_empty() {
                println!(
                    "            {} spectators received nothing; first indices {:?}",
                    starved.len(),
                    &starved[..starved.len().min(8)]
                );
            }
            let mut rates: Vec<f64> = counters
                .iter()
                .zip(&before)
                .map(|(c, b)| (c.load(Ordering::Relaxed) - b) as f64 / MEASURE.as_secs_f64())
                .collect();
            rates.sort_by(f64::total_cmp);
            let overruns = state.metrics.tick_overruns.get() - overruns0;
            let dropped = state.metrics.snapshots_dropped.get() - dropped0;
            let mbps =
                (bytes.load(Ordering::Relaxed) - bytes0) as f64 / MEASURE.as_secs_f64() / 1e6;
            let p1 = rates[rates.len() / 100];
            println!(
                "{:>11} {:>14.1} {:>14.1} {:>14.1} {:>9.1} {:>10} {:>10} {:>12.1}",
                level,
                rates[rates.len() / 2],
                p1,
                rates[0],
                tick_rate,
                overruns,
                dropped,
                mbps
            );
            if p1 < 0.95 * RATE || tick_rate < 0.99 * 60.0 {
                println!("not kept at {level}: the largest level kept is the one before");
                break;
            }
        }
    });
}
