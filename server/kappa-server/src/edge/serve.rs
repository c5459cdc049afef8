//! The accept loop (in place of `axum::serve`, which sets no timer and so no header timeout):
//! each connection is served by hyper's HTTP/1 server with upgrades, with
//! - the per-client connection limit (the peer's address; a trusted proxy is not limited here,
//!   its clients are limited by the address it forwards): over it, every request is answered 429
//!   and the connection closed; at twice it, the socket is closed unread;
//! - hyper's header read timeout, which also bounds an idle keep-alive connection (hyper starts
//!   the same timer while it waits for the next request);
//! - the peer address in each request's extensions ([`Peer`]);
//! - graceful shutdown: once `stop` resolves, no more accepts, in-flight requests finish.

use std::convert::Infallible;
use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use axum::Router;
use axum::response::IntoResponse;
use hyper::body::Incoming;
use hyper::server::conn::http1;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::net::{TcpListener, TcpStream};
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;
use tower_service::Service;
use tracing::{debug, error, info, warn};

use super::client_ip::client_key;
use super::limits::{Admission, Clients, Limit, Refusal};

/// How long shutdown waits for open HTTP connections to finish their requests.
const CONNECTION_DRAIN_TIMEOUT: Duration = Duration::from_secs(10);

/// The TCP peer of a request (a request extension; the client may be another address when the
/// peer is a trusted proxy: see `client_ip`).
#[derive(Clone, Copy, Debug)]
pub struct Peer(pub SocketAddr);

/// Serve `router` on `listener` until `stop` resolves, then let open requests finish.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    clients: Arc<Clients>,
    stop: impl Future<Output = ()>,
) {
    let connections = TaskTracker::new();
    let graceful = CancellationToken::new();
    tokio::pin!(stop);
    loop {
        let (stream, peer) = tokio::select! {
            () = &mut stop => break,
            accepted = listener.accept() => match accepted {
                Ok(a) => {
                    // No Nagle: a snapshot is a small write every 33 ms, and with Nagle each
                    // one waits for the ACK of the one before whenever the round trip is longer
                    // than that (kappa-bench-link: at 100 ms RTT, loss 0, the gap p99 was
                    // 126 ms, snapshots arriving in bursts of three). Browsers set it too.
                    let _ = a.0.set_nodelay(true);
                    a
                }
                Err(e) => {
                    accept_error(e).await;
                    continue;
                }
            },
        };
        let trusted = clients.config().trusted_proxies.contains(peer.ip());
        let (slot, refusal) = if trusted {
            (None, None)
        } else {
            let key = client_key(peer.ip());
            match clients.connection(key, Instant::now()) {
                Admission::Serve(s) => (Some(s), None),
                Admission::Refuse(s, r) => {
                    clients.refused(key, r, Instant::now());
                    (Some(s), Some(r))
                }
                Admission::Drop => {
                    clients.refused(
                        key,
                        Refusal {
                            limit: Limit::Connections,
                            retry_after: None,
                        },
                        Instant::now(),
                    );
                    drop(stream);
                    continue;
                }
            }
        };
        let router = router.clone();
        let clients = clients.clone();
        let graceful = graceful.clone();
        connections.spawn(async move {
            serve_connection(stream, peer, router, refusal, &clients, graceful).await;
            drop(slot);
        });
    }
    graceful.cancel();
    connections.close();
    info!(
        open = connections.len(),
        "shutdown: no more connections accepted"
    );
    if tokio::time::timeout(CONNECTION_DRAIN_TIMEOUT, connections.wait())
        .await
        .is_err()
    {
        warn!(
            open = connections.len(),
            "shutdown: HTTP connections still open after the drain timeout"
        );
    }
}

/// As `axum::serve`: errors of one connection are skipped, others (out of file descriptors)
/// pause the loop for a second.
async fn accept_error(e: std::io::Error) {
    use std::io::ErrorKind::{ConnectionAborted, ConnectionRefused, ConnectionReset};
    if matches!(
        e.kind(),
        ConnectionRefused | ConnectionAborted | ConnectionReset
    ) {
        return;
    }
    error!("accept error: {e}");
    tokio::time::sleep(Duration::from_secs(1)).await;
}

async fn serve_connection(
    stream: TcpStream,
    peer: SocketAddr,
    router: Router,
    refusal: Option<Refusal>,
    clients: &Clients,
    graceful: CancellationToken,
) {
    // Whether a request head arrived: a timeout after one is an idle keep-alive connection
    // closing, not a refusal.
    let served = Arc::new(AtomicBool::new(false));
    let seen = served.clone();
    let service = hyper::service::service_fn(move |mut req: hyper::Request<Incoming>| {
        let mut router = router.clone();
        seen.store(true, Ordering::Relaxed);
        async move {
            if let Some(r) = refusal {
                let mut resp = r.into_response();
                resp.headers_mut().insert(
                    axum::http::header::CONNECTION,
                    axum::http::HeaderValue::from_static("close"),
                );
                return Ok::<_, Infallible>(resp);
            }
            req.extensions_mut().insert(Peer(peer));
            // A Router is always ready (its `poll_ready` returns `Ready(Ok(()))`).
            router.call(req).await
        }
    });
    let mut builder = http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(clients.config().header_read_timeout)
        .keep_alive(refusal.is_none());
    let conn = builder
        .serve_connection(TokioIo::new(stream), service)
        .with_upgrades();
    tokio::pin!(conn);
    let result = tokio::select! {
        r = conn.as_mut() => r,
        () = graceful.cancelled() => {
            conn.as_mut().graceful_shutdown();
            conn.await
        }
    };
    if let Err(e) = result {
        if e.is_timeout() && !served.load(Ordering::Relaxed) {
            let key = client_key(peer.ip());
            clients.refused(
                key,
                Refusal {
                    limit: Limit::HeaderTimeout,
                    retry_after: None,
                },
                Instant::now(),
            );
        } else if e.is_timeout() {
            debug!(%peer, "idle keep-alive connection closed");
        } else {
            debug!(%peer, "connection ended: {e}");
        }
    }
}
