//! The emulator against its settings, over real sockets in the two namespaces:
//! - UDP echo across the link: no round trip under `2·delay`, the median within 2 ms (plus
//!   scheduler slack) of `2·delay`; the round-trip loss of ≥ 2000 probes inside the binomial
//!   99 % interval of `1 − (1 − p)²`, and the link's own loss count inside that of `p`.
//! - With jitter: no round trip under `2·(delay − jitter)`, the median under
//!   `2·(delay + jitter)` plus slack, a spread of at least the jitter, and never reordered.
//! - TCP through 2 % loss: a 2 MB transfer arrives whole (TCP retransmits what the link lost;
//!   nothing is emulated at the stream level), with its throughput printed.
//!
//! Never early is exact (every round trip). Being late is the scheduler's doing as much as the
//! link's, and the test shares a busy machine whose stalls reach hundreds of ms: the upper bound
//! is on the median (the setting + 2 ms + 8 ms of scheduler slack), and the tail (p95, max) is
//! printed, not asserted. The tests take a lock so that they run one at a time (the TCP transfer
//! would otherwise load the CPU under the others' probes). Without root or `/dev/net/tun` each test prints why and passes without running.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use kappa_link::{ADDR_A, ADDR_B, Link, LinkConfig, Shape, check_supported};

const MS: Duration = Duration::from_millis(1);
/// Scheduler slack allowed on the median round trip (beyond the 2 ms of the setting).
const SLACK: Duration = Duration::from_millis(8);

/// One test at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    // A poisoned lock only means another test failed.
    SERIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn start(shape: Shape, seed: u64) -> Option<Link> {
    if let Err(e) = check_supported() {
        eprintln!("SKIPPED (this machine cannot run the link emulator): {e}");
        return None;
    }
    let mut config = LinkConfig::symmetric(shape, seed);
    config.max_run = Duration::from_secs(120);
    // The machine can run it, so a setup failure is a failure.
    Some(Link::start(&config).expect("link setup"))
}

/// An echo server on B's side until `stop`.
fn echo_on_b(link: &Link, port: u16, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<()> {
    let sock = link
        .b()
        .run_in(move || UdpSocket::bind((ADDR_B, port)))
        .expect("enter B")
        .expect("bind echo");
    sock.set_read_timeout(Some(50 * MS)).expect("timeout");
    std::thread::spawn(move || {
        let mut buf = [0u8; 1500];
        while !stop.load(Ordering::Relaxed) {
            if let Ok((n, from)) = sock.recv_from(&mut buf) {
                let _ = sock.send_to(&buf[..n], from);
            }
        }
    })
}

/// Send `n` numbered probes `every` apart from A to B's echo; the round trips of those that
/// came back (by sequence number) and the order they came back in.
fn probe(link: &Link, port: u16, n: u32, every: Duration) -> (Vec<Option<Duration>>, Vec<u32>) {
    let sock = link
        .a()
        .run_in(|| UdpSocket::bind((ADDR_A, 0)))
        .expect("enter A")
        .expect("bind probe");
    sock.connect(SocketAddr::from((ADDR_B, port)))
        .expect("connect");
    sock.set_read_timeout(Some(20 * MS)).expect("timeout");
    let recv = sock.try_clone().expect("clone");
    let start = Instant::now();
    let receiver = std::thread::spawn(move || {
        let mut got = Vec::new();
        let mut buf = [0u8; 64];
        let mut last = Instant::now();
        while last.elapsed() < Duration::from_secs(1) {
            if let Ok(8) = recv.recv(&mut buf) {
                let seq = u32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]);
                let sent = u32::from_le_bytes([buf[4], buf[5], buf[6], buf[7]]);
                let rtt = start.elapsed() - Duration::from_micros(u64::from(sent));
                got.push((seq, rtt));
                last = Instant::now();
            }
        }
        got
    });
    for i in 0..n {
        let due = start + every * i;
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        let sent = u32::try_from(start.elapsed().as_micros()).expect("a short test");
        let mut msg = [0u8; 8];
        msg[..4].copy_from_slice(&i.to_le_bytes());
        msg[4..].copy_from_slice(&sent.to_le_bytes());
        sock.send(&msg).expect("send");
    }
    let got = receiver.join().expect("receiver");
    let mut rtts = vec![None; n as usize];
    for &(seq, rtt) in &got {
        rtts[seq as usize] = Some(rtt);
    }
    (rtts, got.iter().map(|&(s, _)| s).collect())
}

/// `|x − n·p| ≤ z·√(n·p·(1−p)) + 1` with z = 2.576 (99 %).
fn in_binomial_99(x: u64, n: u64, p: f64) -> bool {
    let mean = n as f64 * p;
    (x as f64 - mean).abs() <= 2.576 * (mean * (1.0 - p)).sqrt() + 1.0
}

#[test]
fn udp_round_trip_and_loss_match_settings() {
    let _serial = serial();
    let delay = 20 * MS;
    let loss = 0.05;
    let Some(link) = start(Shape::with(delay, Duration::ZERO, loss), 42) else {
        return;
    };
    let stop = Arc::new(AtomicBool::new(false));
    let echo = echo_on_b(&link, 9000, stop.clone());
    let n = 2500u32;
    let (rtts, _) = probe(&link, 9000, n, 2 * MS);
    stop.store(true, Ordering::Relaxed);
    echo.join().expect("echo");

    let mut back: Vec<Duration> = rtts.iter().flatten().copied().collect();
    back.sort();
    let lost = u64::from(n) - back.len() as u64;
    let q = 1.0 - (1.0 - loss) * (1.0 - loss);
    let median = back[back.len() / 2];
    let stats = link.stats();
    eprintln!(
        "UDP: {n} probes, {lost} lost (expected {:.0}); RTT min {:?} median {:?} max {:?}; link {stats:?}",
        q * f64::from(n),
        back[0],
        median,
        back[back.len() - 1]
    );
    assert!(
        in_binomial_99(lost, u64::from(n), q),
        "round-trip loss {lost} of {n}, p = {q}"
    );
    let a = stats.a_to_b;
    assert!(
        in_binomial_99(a.lost, a.arrived, loss),
        "A→B lost {} of {}",
        a.lost,
        a.arrived
    );
    assert!(
        back[0] >= 2 * delay,
        "a round trip shorter than the delay: {:?}",
        back[0]
    );
    assert!(
        median <= 2 * delay + 2 * MS + SLACK,
        "median round trip {median:?}"
    );
}

#[test]
fn jitter_stays_in_bounds_and_never_reorders() {
    let _serial = serial();
    let (delay, jitter) = (30 * MS, 10 * MS);
    let Some(link) = start(Shape::with(delay, jitter, 0.0), 7) else {
        return;
    };
    let stop = Arc::new(AtomicBool::new(false));
    let echo = echo_on_b(&link, 9001, stop.clone());
    let n = 600u32;
    let (rtts, order) = probe(&link, 9001, n, 5 * MS);
    stop.store(true, Ordering::Relaxed);
    echo.join().expect("echo");

    let mut back: Vec<Duration> = rtts.iter().flatten().copied().collect();
    back.sort();
    let pct = |q: usize| back[(back.len() - 1) * q / 100];
    eprintln!(
        "jitter: {} of {n} back, RTT min {:?} p5 {:?} median {:?} p95 {:?} max {:?}",
        back.len(),
        back[0],
        pct(5),
        pct(50),
        pct(95),
        back[back.len() - 1]
    );
    assert_eq!(back.len(), n as usize, "no loss configured");
    assert!(order.windows(2).all(|w| w[0] < w[1]), "reordered");
    assert!(
        back[0] >= 2 * (delay - jitter),
        "round trip {:?} below 2·(delay − jitter)",
        back[0]
    );
    assert!(
        pct(50) <= 2 * (delay + jitter) + SLACK,
        "median round trip {:?}",
        pct(50)
    );
    // The jitter is there: the round trips spread over at least one jitter's width.
    assert!(
        pct(95) - pct(5) >= jitter,
        "no spread: p5 {:?} p95 {:?}",
        pct(5),
        pct(95)
    );
}

#[test]
fn tcp_transfer_survives_loss() {
    let _serial = serial();
    let loss = 0.02;
    let Some(link) = start(Shape::with(10 * MS, Duration::ZERO, loss), 3) else {
        return;
    };
    let listener = link
        .b()
        .run_in(|| TcpListener::bind((ADDR_B, 9002)))
        .expect("enter B")
        .expect("listen");
    let size = 2_000_000usize;
    let server = std::thread::spawn(move || {
        let (mut s, _) = listener.accept().expect("accept");
        s.set_read_timeout(Some(Duration::from_secs(30)))
            .expect("timeout");
        let mut got = Vec::with_capacity(size);
        s.read_to_end(&mut got).expect("read");
        got
    });
    let data: Vec<u8> = (0..size).map(|i| (i * 7 + i / 251) as u8).collect();
    let t0 = Instant::now();
    let mut client = link
        .a()
        .run_in(|| TcpStream::connect((ADDR_B, 9002)))
        .expect("enter A")
        .expect("connect");
    client
        .set_write_timeout(Some(Duration::from_secs(30)))
        .expect("timeout");
    client.write_all(&data).expect("write");
    client
        .shutdown(std::net::Shutdown::Write)
        .expect("shutdown");
    let got = server.join().expect("server");
    let secs = t0.elapsed().as_secs_f64();
    let stats = link.stats();
    eprintln!(
        "TCP: {size} bytes in {secs:.2} s ({:.2} Mbit/s) through {loss} loss; link {stats:?}",
        size as f64 * 8.0 / secs / 1e6
    );
    assert!(
        got == data,
        "the stream arrived altered ({} bytes)",
        got.len()
    );
    assert!(
        stats.a_to_b.lost > 0,
        "the link lost nothing on the way: the test proves nothing"
    );
}
