//! What both benches do around each raw client of a level: connect it over either transport
//! (WebTransport with retries), report to the level's gatherer whether it connected, and the
//! notes printed under a level's row (sessions the server ended, UDP datagrams dropped, how
//! long connecting took).

use std::sync::Arc;
use std::sync::atomic::AtomicU64;

use tokio::net::TcpStream;
use tokio::sync::{OwnedSemaphorePermit, mpsc};
use wtransport::Endpoint;
use wtransport::endpoint::endpoint_side::Client;

use super::Transport;
use super::wire::{self, Endpoints, WtSession};

/// A connected client, either transport.
pub(crate) enum Conn {
    Ws(TcpStream),
    Wt(WtSession),
}

/// Where a client says whether it connected: `Some(its snapshot counter)` or `None`.
pub(crate) type Done = mpsc::UnboundedSender<Option<Arc<AtomicU64>>>;

/// Connect one client to `url` over `transport` (WebTransport through `endpoint`, up to 3
/// tries) and send `join`. Connected: release `permit` (a handshake slot), then report
/// `Some(snaps)` on `done`. Not connected: report `None` (and say why, for WebTransport).
pub(crate) async fn connect_reporting(
    transport: Transport,
    endpoint: Option<Arc<Endpoint<Client>>>,
    url: &str,
    join: &[u8],
    permit: OwnedSemaphorePermit,
    done: Done,
    snaps: Arc<AtomicU64>,
) -> Option<Conn> {
    let conn = match transport {
        Transport::Ws => wire::ws_connect(url, join).await.map(Conn::Ws),
        Transport::Wt => {
            let endpoint = endpoint.expect("WebTransport");
            match wire::wt_connect_retrying(&endpoint, url, join, 3).await {
                Ok(s) => Some(Conn::Wt(s)),
                Err(e) => {
                    eprintln!("WebTransport session not opened: {e}");
                    None
                }
            }
        }
    };
    let Some(conn) = conn else {
        let _ = done.send(None);
        return None;
    };
    drop(permit);
    let _ = done.send(Some(snaps));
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
