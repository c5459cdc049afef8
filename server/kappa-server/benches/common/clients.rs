//! What both benches do around each raw client of a level: [`Connector`] (the client
//! endpoints, the handshake slots) hands out a [`Connect`] per client; [`spawn_client`]
//! connects it over either transport (WebTransport with retries), reports to the level's
//! gatherer whether it connected, and runs it. Then what is printed under a level's row:
//! [`Ends`] (sessions the server ended), [`UdpDrops`] (datagrams the kernel dropped),
//! [`print_level_notes`].

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use kappa_proto::consts::{MSG_ERROR, MSG_KICK};

use tokio::net::TcpStream;
use tokio::sync::{OwnedSemaphorePermit, Semaphore, mpsc};
use tokio::task::JoinHandle;
use wtransport::Endpoint;
use wtransport::endpoint::endpoint_side::Client;

use super::Transport;
use super::wire::{self, Endpoints, WtSession};

/// A connected client, either transport.
enum Conn {
    Ws(TcpStream),
    Wt(WtSession),
}

/// Where a client says whether it connected: `Some(its snapshot counter)` or `None`.
pub(crate) type Done = mpsc::UnboundedSender<Option<Arc<AtomicU64>>>;

/// One client of a level to connect.
pub(crate) struct Connect {
    pub(crate) transport: Transport,
    /// The client endpoint, for WebTransport.
    pub(crate) endpoint: Option<Arc<Endpoint<Client>>>,
    pub(crate) url: String,
    /// The encoded `Join`.
    pub(crate) join: Vec<u8>,
    /// A handshake slot, released once connected.
    pub(crate) permit: OwnedSemaphorePermit,
    pub(crate) done: Done,
    /// The client's snapshot counter, reported on `done` once connected.
    pub(crate) snaps: Arc<AtomicU64>,
}

/// Handshakes in flight at once while a level connects.
const CONNECTING: usize = 64;

/// How a bench's clients connect over one transport: the client endpoints (WebTransport) and
/// the handshake slots.
pub(crate) struct Connector {
    transport: Transport,
    pub(crate) endpoints: Endpoints,
    connecting: Arc<Semaphore>,
}

impl Connector {
    /// Clients over `transport` to a server whose certificate hashes to `cert_hash`.
    pub(crate) fn new(transport: Transport, cert_hash: [u8; 32]) -> Self {
        Self {
            transport,
            endpoints: Endpoints::new(cert_hash),
            connecting: Arc::new(Semaphore::new(CONNECTING)),
        }
    }

    /// Client `index`, to `url` with `join`, reporting on `done`: its endpoint (WebTransport),
    /// a fresh snapshot counter and a handshake slot (waiting for one to be free).
    pub(crate) async fn client(
        &mut self,
        index: usize,
        done: &Done,
        url: String,
        join: Vec<u8>,
    ) -> Connect {
        let endpoint = (self.transport == Transport::Wt).then(|| self.endpoints.get(index));
        let permit = self.connecting.clone().acquire_owned().await.expect("open");
        Connect {
            transport: self.transport,
            endpoint,
            url,
            join,
            permit,
            done: done.clone(),
            snaps: Arc::new(AtomicU64::new(0)),
        }
    }
}

/// A task that connects `c` ([`connect_reporting`]) and then runs the client on what it
/// opened: `ws(stream, state)` or `wt(session, state)`.
pub(crate) fn spawn_client<S, Ws, Wt, FutWs, FutWt>(
    c: Connect,
    state: S,
    ws: Ws,
    wt: Wt,
) -> JoinHandle<()>
where
    S: Send + 'static,
    Ws: FnOnce(TcpStream, S) -> FutWs + Send + 'static,
    Wt: FnOnce(WtSession, S) -> FutWt + Send + 'static,
    FutWs: Future<Output = ()> + Send,
    FutWt: Future<Output = ()> + Send,
{
    tokio::spawn(async move {
        match connect_reporting(c).await {
            Some(Conn::Ws(tcp)) => ws(tcp, state).await,
            Some(Conn::Wt(s)) => wt(s, state).await,
            None => {}
        }
    })
}

/// Connect `c` over its transport (WebTransport through its endpoint, up to 3 tries) and send
/// its `Join`. Connected: release the permit, then report `Some(snaps)` on `done`. Not
/// connected: report `None` (and say why, for WebTransport).
async fn connect_reporting(c: Connect) -> Option<Conn> {
    let conn = match c.transport {
        Transport::Ws => wire::ws_connect(&c.url, &c.join).await.map(Conn::Ws),
        Transport::Wt => {
            let endpoint = c.endpoint.expect("WebTransport");
            match wire::wt_connect_retrying(&endpoint, &c.url, &c.join, 3).await {
                Ok(s) => Some(Conn::Wt(s)),
                Err(e) => {
                    eprintln!("WebTransport session not opened: {e}");
                    None
                }
            }
        }
    };
    let Some(conn) = conn else {
        let _ = c.done.send(None);
        return None;
    };
    drop(c.permit);
    let _ = c.done.send(Some(c.snaps));
    Some(conn)
}

/// The UDP datagrams the kernel dropped over a level, at the server's socket and at all the
/// clients' endpoints together: read at the level's start, compared at its end.
pub(crate) struct UdpDrops {
    server_port: u16,
    before: (u64, u64),
}

impl UdpDrops {
    /// The counts now, for the server's socket on `server_port` and `endpoints`.
    pub(crate) fn start(server_port: u16, endpoints: &Endpoints) -> Self {
        Self {
            server_port,
            before: read_drops(server_port, endpoints),
        }
    }

    /// Dropped since [`UdpDrops::start`]: (at the server's socket, at the clients').
    pub(crate) fn since(&self, endpoints: &Endpoints) -> (u64, u64) {
        let now = read_drops(self.server_port, endpoints);
        (now.0 - self.before.0, now.1 - self.before.1)
    }
}

fn read_drops(server_port: u16, endpoints: &Endpoints) -> (u64, u64) {
    (
        super::udp_drops(server_port).unwrap_or(0),
        endpoints
            .ports()
            .iter()
            .filter_map(|&p| super::udp_drops(p))
            .sum::<u64>(),
    )
}

/// The sessions the server ended, across a bench's clients: the kicks and errors they received.
#[derive(Default)]
pub(crate) struct Ends {
    count: AtomicU64,
    /// The last kick/error code received (0: none).
    last_code: AtomicU64,
}

impl Ends {
    /// Count `msg` if it is a kick or an error (the type, then a u16 code).
    pub(crate) fn note(&self, msg: &[u8]) {
        if matches!(msg.first(), Some(&(MSG_KICK | MSG_ERROR))) && msg.len() >= 3 {
            self.count.fetch_add(1, Ordering::Relaxed);
            let code = u16::from_le_bytes([msg[1], msg[2]]);
            self.last_code.store(u64::from(code), Ordering::Relaxed);
        }
    }

    /// (sessions ended so far, the last code).
    pub(crate) fn read(&self) -> (u64, u64) {
        (
            self.count.load(Ordering::Relaxed),
            self.last_code.load(Ordering::Relaxed),
        )
    }
}

/// The notes under a level's row, each line indented by `indent` spaces: the sessions the
/// server ended so far (`ended`, the last kick/error code), over WebTransport the datagrams
/// dropped in the level (`wt_drops`: at the server's socket, at the clients' — `who`), and how
/// long connecting the level took.
pub(crate) fn print_level_notes(
    indent: usize,
    who: &str,
    (ended, last_code): (u64, u64),
    wt_drops: Option<(u64, u64)>,
    connect_secs: f64,
) {
    let pad = " ".repeat(indent);
    if ended > 0 {
        println!("{pad}{ended} sessions ended by the server so far (last code {last_code})");
    }
    if let Some((server, clients)) = wt_drops {
        println!(
            "{pad}UDP datagrams dropped (receive buffer full): {server} at the server's socket, \
             {clients} at the {who}'"
        );
    }
    println!("{pad}(connecting this level took {connect_secs:.1} s)");
}
