//! Who a request comes from: the peer address, or, when the peer is a trusted proxy
//! (`--trusted-proxy`), the right-most address of `X-Forwarded-For` that is not one of the
//! trusted proxies (the left part of that header is whatever the client chose to send).
//! Clients are keyed by IPv4 address or IPv6 /64 (one host usually holds a whole /64).

use std::net::{IpAddr, Ipv6Addr, SocketAddr};
use std::str::FromStr;

use axum::http::HeaderMap;
use ipnet::IpNet;

/// The networks whose `X-Forwarded-For` is believed (`--trusted-proxy`, IP or CIDR each).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TrustedProxies(Vec<IpNet>);

impl FromStr for TrustedProxies {
    type Err = String;

    /// A comma-separated list of addresses (`10.0.0.5`) and networks (`10.0.0.0/8`, `fd00::/8`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut nets = Vec::new();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let net = match IpNet::from_str(part) {
                Ok(n) => n,
                Err(_) => IpAddr::from_str(part)
                    .map(IpNet::from)
                    .map_err(|_| format!("not an IP address or CIDR network: {part:?}"))?,
            };
            nets.push(net);
        }
        Ok(Self(nets))
    }
}

impl TrustedProxies {
    /// Add the networks of `other`.
    pub fn extend(&mut self, other: Self) {
        self.0.extend(other.0);
    }

    /// Whether no proxy is trusted.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether `ip` is one of the trusted proxies.
    #[must_use]
    pub fn contains(&self, ip: IpAddr) -> bool {
        let ip = canonical(ip);
        self.0.iter().any(|n| n.contains(&ip))
    }

    /// The client of a request from `peer` with `headers`.
    #[must_use]
    pub fn client_ip(&self, peer: IpAddr, headers: &HeaderMap) -> IpAddr {
        let mut client = canonical(peer);
        if !self.contains(client) {
            return client;
        }
        // Every X-Forwarded-For line, as one list, read from the right (the nearest hop first).
        let hops: Vec<&str> = headers
            .get_all("x-forwarded-for")
            .iter()
            .filter_map(|v| v.to_str().ok())
            .flat_map(|v| v.split(','))
            .map(str::trim)
            .collect();
        for hop in hops.iter().rev() {
            let Some(ip) = parse_hop(hop) else {
                // A trusted proxy wrote something unreadable: the last address it vouched for.
                break;
            };
            client = ip;
            if !self.contains(ip) {
                break;
            }
        }
        client
    }
}

/// One entry of `X-Forwarded-For`: an address, possibly with a port (`1.2.3.4:5`, `[::1]:5`).
fn parse_hop(hop: &str) -> Option<IpAddr> {
    IpAddr::from_str(hop)
        .or_else(|_| SocketAddr::from_str(hop).map(|s| s.ip()))
        .ok()
        .map(canonical)
}

/// IPv4-mapped IPv6 addresses (`::ffff:1.2.3.4`, a dual-stack socket's view) as IPv4.
fn canonical(ip: IpAddr) -> IpAddr {
    match ip {
        IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(ip, IpAddr::V4),
        IpAddr::V4(_) => ip,
    }
}

/// The key the per-client limits count under: the IPv4 address, or the IPv6 /64.
#[must_use]
pub fn client_key(ip: IpAddr) -> IpAddr {
    match canonical(ip) {
        IpAddr::V6(v6) => {
            let s = v6.segments();
            IpAddr::V6(Ipv6Addr::new(s[0], s[1], s[2], s[3], 0, 0, 0, 0))
        }
        v4 => v4,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn xff(lines: &[&str]) -> HeaderMap {
        let mut h = HeaderMap::new();
        for l in lines {
            h.append("x-forwarded-for", HeaderValue::from_str(l).expect("ascii"));
        }
        h
    }

    fn ip(s: &str) -> IpAddr {
        s.parse().expect("an address")
    }

    #[test]
    fn the_peer_unless_it_is_trusted() {
        let none = TrustedProxies::default();
        assert_eq!(
            none.client_ip(ip("9.9.9.9"), &xff(&["1.1.1.1"])),
            ip("9.9.9.9")
        );
        let t: TrustedProxies = "10.0.0.0/8, 192.168.1.7".parse().expect("parses");
        // Direct, untrusted peer: its header is ignored.
        assert_eq!(
            t.client_ip(ip("9.9.9.9"), &xff(&["1.1.1.1"])),
            ip("9.9.9.9")
        );
        // Through a trusted proxy: the right-most untrusted hop, whatever the client prepended.
        let h = xff(&["6.6.6.6, 1.1.1.1", "10.2.3.4"]);
        assert_eq!(t.client_ip(ip("192.168.1.7"), &h), ip("1.1.1.1"));
        // Only trusted hops: the left-most of them.
        assert_eq!(
            t.client_ip(ip("10.0.0.1"), &xff(&["10.0.0.9"])),
            ip("10.0.0.9")
        );
        // No header: the proxy itself.
        assert_eq!(
            t.client_ip(ip("10.0.0.1"), &HeaderMap::new()),
            ip("10.0.0.1")
        );
        // Garbage from a trusted hop stops the walk at the last address vouched for.
        assert_eq!(
            t.client_ip(ip("10.0.0.1"), &xff(&["1.1.1.1, junk, 10.0.0.2"])),
            ip("10.0.0.2")
        );
        // Ports and mapped addresses.
        assert_eq!(
            t.client_ip(ip("10.0.0.1"), &xff(&["[2001:db8::1]:443"])),
            ip("2001:db8::1")
        );
        assert_eq!(
            t.client_ip(ip("::ffff:10.0.0.1"), &xff(&["1.2.3.4:80"])),
            ip("1.2.3.4")
        );
    }

    #[test]
    fn parsing_and_keys() {
        assert!("10.0.0.0/33".parse::<TrustedProxies>().is_err());
        assert!("nope".parse::<TrustedProxies>().is_err());
        let t: TrustedProxies = "::1,127.0.0.1".parse().expect("parses");
        assert!(t.contains(ip("::1")) && t.contains(ip("::ffff:127.0.0.1")));
        assert!(!t.contains(ip("127.0.0.2")));
        assert_eq!(client_key(ip("2001:db8:1:2:3:4:5:6")), ip("2001:db8:1:2::"));
        assert_eq!(client_key(ip("::ffff:1.2.3.4")), ip("1.2.3.4"));
        assert_eq!(client_key(ip("1.2.3.4")), ip("1.2.3.4"));
    }
}
