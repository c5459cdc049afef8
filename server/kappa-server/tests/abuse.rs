//! The abuse suite (issue #15): one abusive client must not deny the game to the others. Real
//! sockets on loopback only; another client is another loopback address (127.0.0.0/8 is all
//! loopback on Linux) or, behind a trusted proxy, another `X-Forwarded-For`. Every loop is
//! bounded; timing is asserted only loosely (the figures are printed).

mod support;

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use kappa_proto::consts::ERR_JOIN_EXPECTED;
use kappa_server::edge::bucket::Rate;
use kappa_server::edge::headers::{HASHED_ASSET_CACHE, NO_CACHE};
use support::{Ended, TestServer, expect_end};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpSocket, TcpStream};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;

const ABUSER: IpAddr = IpAddr::V4(Ipv4Addr::new(127, 0, 0, 1));

fn loopback(n: u8) -> IpAddr {
    IpAddr::V4(Ipv4Addr::new(127, 0, 0, n))
}

/// An HTTP client whose connections come from `from`.
fn client_from(from: IpAddr) -> reqwest::Client {
    reqwest::Client::builder()
        .local_address(from)
        .build()
        .expect("client")
}

/// A TCP connection from `from` to `server`.
async fn tcp_from(from: IpAddr, server: SocketAddr) -> TcpStream {
    let s = TcpSocket::new_v4().expect("socket");
    s.bind(SocketAddr::new(from, 0)).expect("bind");
    s.connect(server).await.expect("connect")
}

/// The response head on `stream` (until the blank line), or `None` if it closed first or
/// nothing came within `within`.
async fn response_head(stream: &mut TcpStream, within: Duration) -> Option<String> {
    let mut buf = Vec::new();
    let mut chunk = [0u8; 4096];
    let read = async {
        loop {
            match stream.read(&mut chunk).await {
                Ok(0) | Err(_) => return None,
                Ok(n) => buf.extend_from_slice(&chunk[..n]),
            }
            if let Some(end) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
                return Some(String::from_utf8_lossy(&buf[..end]).into_owned());
            }
        }
    };
    tokio::time::timeout(within, read).await.ok().flatten()
}

/// How long until the server closed `stream` (reads 0 or fails), reading and dropping whatever
/// comes; `None` if still open after `within`.
async fn closed_after(stream: &mut TcpStream, within: Duration) -> Option<Duration> {
    let t0 = Instant::now();
    let mut chunk = [0u8; 4096];
    let wait = async {
        loop {
            match stream.read(&mut chunk).await {
                Ok(0) | Err(_) => return,
                Ok(_) => {}
            }
        }
    };
    tokio::time::timeout(within, wait)
        .await
        .ok()
        .map(|()| t0.elapsed())
}

/// `GET /healthz` from `from`: the latency of a 200.
async fn healthz(http: &reqwest::Client, server: &TestServer) -> Duration {
    let t0 = Instant::now();
    let r = http
        .get(server.url("/healthz"))
        .timeout(Duration::from_secs(5))
        .send()
        .await
        .expect("/healthz answers");
    assert_eq!(r.status(), 200);
    t0.elapsed()
}

async fn post_match(http: &reqwest::Client, server: &TestServer) -> reqwest::Response {
    http.post(server.url("/api/matches"))
        .json(&serde_json::json!({"surface": "torus"}))
        .send()
        .await
        .expect("POST")
}

/// The refusal's limit name, after checking it is a 429 with `Retry-After`.
async fn refused_limit(r: reqwest::Response) -> String {
    assert_eq!(r.status(), 429);
    let retry: u64 = r
        .headers()
        .get("retry-after")
        .expect("Retry-After")
        .to_str()
        .expect("ascii")
        .parse()
        .expect("seconds");
    assert!(retry >= 1);
    let body: serde_json::Value = r.json().await.expect("JSON");
    assert_eq!(body["retry_after_seconds"], retry);
    assert!(body["error"].as_str().is_some_and(|e| !e.is_empty()));
    body["limit"].as_str().expect("names the limit").to_owned()
}

async fn refused_total(server: &TestServer, limit: &str) -> u64 {
    // From an address no test abuses.
    let text = client_from(loopback(250))
        .get(server.url("/metrics"))
        .send()
        .await
        .expect("metrics")
        .text()
        .await
        .expect("text");
    let key = format!("kappa_http_refused_total{{limit=\"{limit}\"}} ");
    text.lines()
        .find_map(|l| l.strip_prefix(&key))
        .map_or(0, |v| v.trim().parse().expect("a count"))
}

#[tokio::test]
async fn a_creation_flood_gets_429_and_a_newcomer_still_hosts() {
    let server = TestServer::start(|c| {
        c.edge.create_rate = Rate::new(3, 6);
        c.edge.max_open_matches_per_client = 0;
    })
    .await;
    let abuser = client_from(ABUSER);
    let mut created = 0;
    let mut refused = 0;
    for _ in 0..20 {
        let r = post_match(&abuser, &server).await;
        if r.status() == 201 {
            created += 1;
        } else {
            assert_eq!(refused_limit(r).await, "match_creation");
            refused += 1;
        }
    }
    println!("creation flood: {created} created, {refused} refused");
    assert_eq!((created, refused), (3, 17), "the burst, then 429");
    let newcomer = client_from(loopback(2));
    assert_eq!(post_match(&newcomer, &server).await.status(), 201);
    assert_eq!(refused_total(&server, "match_creation").await, 17);
}

#[tokio::test]
async fn behind_a_trusted_proxy_each_forwarded_address_is_a_client() {
    let server = TestServer::start(|c| {
        c.edge.create_rate = Rate::new(1, 1);
        c.edge.trusted_proxies = "127.0.0.1".parse().expect("parses");
    })
    .await;
    let proxy = client_from(ABUSER);
    let post = |xff: &'static str| {
        proxy
            .post(server.url("/api/matches"))
            .header("x-forwarded-for", xff)
            .json(&serde_json::json!({"surface": "torus"}))
            .send()
    };
    assert_eq!(post("203.0.113.7").await.expect("POST").status(), 201);
    let again = post("203.0.113.7").await.expect("POST");
    assert_eq!(refused_limit(again).await, "match_creation");
    // A forged left part does not make another client: the right-most untrusted hop counts.
    let forged = post("198.51.100.1, 203.0.113.7").await.expect("POST");
    assert_eq!(refused_limit(forged).await, "match_creation");
    assert_eq!(post("203.0.113.8").await.expect("POST").status(), 201);
    // An untrusted peer's header is ignored: 127.0.0.2 is the client.
    let direct = client_from(loopback(2));
    let spoof = direct
        .post(server.url("/api/matches"))
        .header("x-forwarded-for", "203.0.113.99")
        .json(&serde_json::json!({"surface": "torus"}))
        .send()
        .await
        .expect("POST");
    assert_eq!(spoof.status(), 201);
    let spoof2 = post_match(&direct, &server).await;
    assert_eq!(refused_limit(spoof2).await, "match_creation");
}

#[tokio::test]
async fn open_matches_are_capped_per_client_and_unjoined_ones_are_reclaimed() {
    let server = TestServer::start(|c| {
        c.edge.max_open_matches_per_client = 2;
        c.edge.unjoined_match_timeout = Duration::from_secs(1);
    })
    .await;
    let host = client_from(ABUSER);
    let mut ids = Vec::new();
    for _ in 0..2 {
        let r = post_match(&host, &server).await;
        assert_eq!(r.status(), 201);
        let v: serde_json::Value = r.json().await.expect("JSON");
        ids.push(v["id"].as_str().expect("id").to_owned());
    }
    assert_eq!(
        refused_limit(post_match(&host, &server).await).await,
        "open_matches"
    );
    // The host's own session does not make a match less open; another client's does.
    let own = support::raw(server.addr, &format!("/ws/{}?role=spectator", ids[0])).await;
    assert_eq!(
        refused_limit(post_match(&host, &server).await).await,
        "open_matches"
    );
    let other = tcp_from(loopback(3), server.addr).await;
    let (guest, _) = tokio_tungstenite::client_async(
        format!("ws://{}/ws/{}?role=spectator", server.addr, ids[1]),
        other,
    )
    .await
    .expect("the guest upgrades");
    let r = post_match(&host, &server).await;
    assert_eq!(r.status(), 201, "a joined match frees a place");
    let v: serde_json::Value = r.json().await.expect("JSON");
    let unjoined = v["id"].as_str().expect("id").to_owned();
    // Nobody ever connects to the third: it ends after the unjoined timeout (1 s here).
    let t0 = Instant::now();
    let mut gone = None;
    for _ in 0..100 {
        if server.state.registry.get(&unjoined).is_none() {
            gone = Some(t0.elapsed());
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let gone = gone.expect("the unjoined match is reclaimed");
    println!("unjoined match reclaimed after {gone:?} (timeout 1 s)");
    assert!(
        server.state.registry.get(&ids[0]).is_some()
            && server.state.registry.get(&ids[1]).is_some()
    );
    drop((own, guest));
}

#[tokio::test]
async fn the_lobby_polling_rate_is_per_client() {
    let server = TestServer::start(|c| c.edge.lobby_rate = Rate::new(5, 60)).await;
    let poller = client_from(ABUSER);
    for _ in 0..5 {
        let r = poller
            .get(server.url("/api/matches"))
            .send()
            .await
            .expect("GET");
        assert_eq!(r.status(), 200);
    }
    let r = poller
        .get(server.url("/api/matches"))
        .send()
        .await
        .expect("GET");
    assert_eq!(refused_limit(r).await, "lobby_polling");
    let r = poller
        .get(server.url("/api/matches/ABCDEF"))
        .send()
        .await
        .expect("GET");
    assert_eq!(refused_limit(r).await, "lobby_polling");
    let other = client_from(loopback(2));
    let r = other
        .get(server.url("/api/matches"))
        .send()
        .await
        .expect("GET");
    assert_eq!(r.status(), 200);
}

#[tokio::test]
async fn a_connection_flood_leaves_room_for_others() {
    const CAP: usize = 8;
    let server = TestServer::start(|c| c.edge.max_connections_per_client = CAP as u32).await;
    // The abuser holds CAP idle connections: all admitted.
    let mut held = Vec::new();
    for _ in 0..CAP {
        held.push(tcp_from(ABUSER, server.addr).await);
    }
    tokio::time::sleep(Duration::from_millis(100)).await;
    // The next ones are answered 429 (up to twice the cap), then closed unanswered.
    let mut over = tcp_from(ABUSER, server.addr).await;
    over.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await
        .expect("write");
    let head = response_head(&mut over, Duration::from_secs(5))
        .await
        .expect("an answer");
    assert!(head.starts_with("HTTP/1.1 429"), "{head}");
    assert!(
        head.to_ascii_lowercase().contains("retry-after: 1"),
        "{head}"
    );
    for _ in 0..CAP {
        held.push(tcp_from(ABUSER, server.addr).await);
    }
    tokio::time::sleep(Duration::from_millis(100)).await;
    let mut dropped = tcp_from(ABUSER, server.addr).await;
    let _ = dropped
        .write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await;
    assert_eq!(
        response_head(&mut dropped, Duration::from_secs(5)).await,
        None,
        "closed unanswered"
    );
    // Another client is served at once.
    let other = client_from(loopback(2));
    let latency = healthz(&other, &server).await;
    println!(
        "connection flood: {} held by one client; /healthz for another in {latency:?}",
        held.len()
    );
    assert!(refused_total(&server, "connections_per_client").await >= 2);
    // The places come back when the flood goes.
    drop((held, over, dropped));
    tokio::time::sleep(Duration::from_millis(200)).await;
    let again = healthz(&client_from(ABUSER), &server).await;
    println!("after the flood, the abuser is served again in {again:?}");
}

#[tokio::test]
async fn websocket_sessions_are_capped_per_client() {
    let server = TestServer::start(|c| c.edge.max_websockets_per_client = 2).await;
    let created = server.create(serde_json::json!({"surface": "torus"})).await;
    let path = format!("/ws/{}?role=spectator", created.id);
    let a = support::raw(server.addr, &path).await;
    let b = support::raw(server.addr, &path).await;
    let third = tokio_tungstenite::connect_async(format!("ws://{}{path}", server.addr)).await;
    match third {
        Err(tokio_tungstenite::tungstenite::Error::Http(r)) => assert_eq!(r.status(), 429),
        other => panic!("the third session is refused: {:?}", other.map(|_| ())),
    }
    let stream = tcp_from(loopback(2), server.addr).await;
    let c = tokio_tungstenite::client_async(format!("ws://{}{path}", server.addr), stream).await;
    assert!(c.is_ok(), "another client still connects");
    drop((a, b, c));
}

#[tokio::test]
async fn slow_header_and_slow_body_clients_are_cut_while_healthz_answers() {
    let server = TestServer::start(|c| {
        c.edge.header_read_timeout = Duration::from_secs(1);
        c.edge.request_timeout = Duration::from_secs(1);
    })
    .await;
    // Many slow-header clients (each its own address, under the per-client cap), dripping a
    // header byte every 200 ms; one slow-body client; one idle keep-alive connection.
    let mut slow_headers = Vec::new();
    for i in 0..20u8 {
        let mut s = tcp_from(loopback(10 + i), server.addr).await;
        s.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n")
            .await
            .expect("write");
        slow_headers.push(s);
    }
    let mut slow_body = tcp_from(loopback(40), server.addr).await;
    slow_body
        .write_all(b"POST /api/matches HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: 100\r\n\r\n{\"surf")
        .await
        .expect("write");
    let mut idle = tcp_from(loopback(41), server.addr).await;
    idle.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .await
        .expect("write");
    let head = response_head(&mut idle, Duration::from_secs(5))
        .await
        .expect("answered");
    assert!(head.starts_with("HTTP/1.1 200"), "{head}");
    let t0 = Instant::now();
    let drip = async {
        for _ in 0..15 {
            for s in &mut slow_headers {
                let _ = s.write_all(b"x").await;
            }
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    };
    let probe = async {
        let other = client_from(loopback(2));
        let mut worst = Duration::ZERO;
        for _ in 0..25 {
            worst = worst.max(healthz(&other, &server).await);
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        worst
    };
    let body_cut = async {
        let head = response_head(&mut slow_body, Duration::from_secs(10)).await;
        (head, t0.elapsed())
    };
    let idle_cut = closed_after(&mut idle, Duration::from_secs(10));
    let ((), worst, (body_head, body_at), idle_at) = tokio::join!(drip, probe, body_cut, idle_cut);
    let mut header_cuts = Vec::new();
    for s in &mut slow_headers {
        header_cuts.push(closed_after(s, Duration::from_secs(10)).await);
    }
    let header_cut = header_cuts.iter().copied().max().flatten();
    println!(
        "slow clients (timeouts 1 s): 20 slow headers all cut: {}; slow body answered {:?} after \
         {body_at:?}; idle keep-alive cut after {idle_at:?}; worst /healthz meanwhile {worst:?}",
        header_cuts.iter().all(Option::is_some),
        body_head.as_deref().and_then(|h| h.lines().next()),
    );
    assert!(
        header_cuts.iter().all(Option::is_some),
        "every slow-header client is cut"
    );
    assert!(header_cut.is_some());
    let body_head = body_head.expect("the slow body is answered");
    assert!(body_head.starts_with("HTTP/1.1 408"), "{body_head}");
    assert!(
        idle_at.is_some(),
        "the idle keep-alive connection is closed"
    );
    assert!(
        worst < Duration::from_secs(5),
        "/healthz answered throughout (worst {worst:?})"
    );
    // The idle keep-alive close is not a refusal: only the 20 that never sent a whole head.
    assert_eq!(refused_total(&server, "header_timeout").await, 20);
    assert_eq!(refused_total(&server, "request_timeout").await, 1);
}

#[tokio::test]
async fn an_8_mib_body_gets_413() {
    let server = TestServer::start(|_| {}).await;
    let mut s = tcp_from(ABUSER, server.addr).await;
    let size = 8 * 1024 * 1024;
    let head = format!(
        "POST /api/matches HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\ncontent-length: {size}\r\n\r\n"
    );
    s.write_all(head.as_bytes()).await.expect("write");
    let (mut rd, mut wr) = s.into_split();
    let writer = tokio::spawn(async move {
        let chunk = vec![b' '; 64 * 1024];
        for _ in 0..(size / chunk.len()) {
            if wr.write_all(&chunk).await.is_err() {
                break;
            }
        }
    });
    let mut buf = vec![0u8; 4096];
    let n = tokio::time::timeout(Duration::from_secs(10), rd.read(&mut buf))
        .await
        .expect("answered in time")
        .expect("read");
    let text = String::from_utf8_lossy(&buf[..n]);
    assert!(text.starts_with("HTTP/1.1 413"), "{text}");
    assert!(text.contains("body_size"), "{text}");
    writer.abort();
    assert_eq!(refused_total(&server, "body_size").await, 1);
}

#[tokio::test]
async fn a_websocket_that_never_joins_is_closed_after_the_handshake_timeout() {
    let server = TestServer::start(|c| c.edge.join_timeout = Duration::from_secs(1)).await;
    let created = server.create(serde_json::json!({"surface": "torus"})).await;
    let t0 = Instant::now();
    let mut ws = support::raw(server.addr, &format!("/ws/{}?role=player", created.id)).await;
    let ended = expect_end(&mut ws).await;
    let at = t0.elapsed();
    println!("no Join: ended with {ended:?} after {at:?} (timeout 1 s)");
    assert!(
        matches!(ended, Ended::Error(ERR_JOIN_EXPECTED, _)),
        "{ended:?}"
    );
    assert!(at >= Duration::from_millis(900), "{at:?}");
    // Then the socket closes.
    let rest = tokio::time::timeout(Duration::from_secs(5), async {
        while let Some(Ok(_)) = ws.next().await {}
    })
    .await;
    assert!(rest.is_ok(), "closed after the error");
}

#[tokio::test]
async fn a_disallowed_origin_is_refused() {
    let server = TestServer::start(|_| {}).await;
    let created = server.create(serde_json::json!({"surface": "torus"})).await;
    let url = format!("ws://{}/ws/{}?role=spectator", server.addr, created.id);
    let with_origin = |origin: &'static str| {
        let mut req = url.as_str().into_client_request().expect("request");
        req.headers_mut()
            .insert("origin", HeaderValue::from_static(origin));
        tokio_tungstenite::connect_async(req)
    };
    match with_origin("https://evil.example").await {
        Err(tokio_tungstenite::tungstenite::Error::Http(r)) => assert_eq!(r.status(), 403),
        other => panic!("refused with 403: {:?}", other.map(|_| ())),
    }
    assert!(
        with_origin("http://localhost:5173").await.is_ok(),
        "localhost pages may"
    );
    let same = format!("http://{}", server.addr);
    let mut req = url.as_str().into_client_request().expect("request");
    req.headers_mut()
        .insert("origin", HeaderValue::from_str(&same).expect("ascii"));
    assert!(
        tokio_tungstenite::connect_async(req).await.is_ok(),
        "the same origin may"
    );
    assert_eq!(refused_total(&server, "origin").await, 1);

    let listed = TestServer::start(|c| {
        c.edge.allowed_origins = "https://play.example".parse().expect("parses");
    })
    .await;
    let created = listed.create(serde_json::json!({"surface": "torus"})).await;
    let url = format!("ws://{}/ws/{}?role=spectator", listed.addr, created.id);
    let mut req = url.as_str().into_client_request().expect("request");
    req.headers_mut()
        .insert("origin", HeaderValue::from_static("https://play.example"));
    assert!(
        tokio_tungstenite::connect_async(req).await.is_ok(),
        "a listed origin may"
    );
    let mut req = url.as_str().into_client_request().expect("request");
    req.headers_mut()
        .insert("origin", HeaderValue::from_static("http://localhost:5173"));
    assert!(
        tokio_tungstenite::connect_async(req).await.is_err(),
        "a list replaces localhost"
    );
}

#[tokio::test]
async fn the_static_client_has_its_security_and_cache_headers() {
    let dir = std::env::temp_dir().join(format!(
        "kappa-abuse-static-{}-{}",
        std::process::id(),
        u64::from_le_bytes(kappa_server::random::random_bytes::<8>())
    ));
    std::fs::create_dir_all(dir.join("assets")).expect("mkdir");
    std::fs::write(
        dir.join("index.html"),
        "<!doctype html><script type=module src=/assets/app-1a2b.js></script>",
    )
    .expect("write");
    std::fs::write(
        dir.join("assets/app-1a2b.js"),
        "console.log('kappa');\n".repeat(64),
    )
    .expect("write");
    let static_dir = dir.clone();
    let server = TestServer::start(move |c| c.static_dir = Some(static_dir)).await;
    let http = reqwest::Client::new();
    let get = |path: &str| {
        http.get(server.url(path))
            .header("accept-encoding", "gzip")
            .send()
    };
    let index = get("/").await.expect("GET /");
    assert_eq!(index.status(), 200);
    let h = index.headers();
    let csp = h["content-security-policy"].to_str().expect("ascii");
    println!("CSP: {csp}");
    assert!(
        csp.contains("script-src 'self'") && csp.contains("default-src 'self'"),
        "{csp}"
    );
    assert!(csp.contains(&format!("ws://{}", server.addr)), "{csp}");
    // 'wasm-unsafe-eval' lets the page compile the replay viewer's WebAssembly; JavaScript
    // eval and inline scripts stay refused.
    let js = csp.replace("'wasm-unsafe-eval'", "");
    assert!(
        !js.contains("unsafe-inline") && !js.contains("unsafe-eval"),
        "{csp}"
    );
    assert_eq!(h["x-content-type-options"], "nosniff");
    assert_eq!(h["referrer-policy"], "no-referrer");
    assert_eq!(h["cross-origin-opener-policy"], "same-origin");
    assert_eq!(h["cache-control"], NO_CACHE);
    let asset = get("/assets/app-1a2b.js").await.expect("GET asset");
    assert_eq!(asset.status(), 200);
    assert_eq!(asset.headers()["cache-control"], HASHED_ASSET_CACHE);
    assert_eq!(
        asset.headers()["content-encoding"],
        "gzip",
        "text is compressed"
    );
    // A missing asset falls back to index.html, which must not be cached for a year.
    let missing = get("/assets/gone-0000.js").await.expect("GET");
    assert_eq!(missing.headers()["cache-control"], NO_CACHE);
    // The API has the headers too.
    let api = get("/api/matches").await.expect("GET");
    assert_eq!(api.headers()["x-content-type-options"], "nosniff");
    let _ = std::fs::remove_dir_all(&dir);
}
