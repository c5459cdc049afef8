//! Which pages may open a WebSocket session (`--allowed-origin`): the page's own origin always;
//! then either the listed origins or, with none listed, pages served from localhost. A request
//! with no `Origin` is not from a browser page (bots, tests) and is let through: the policy stops
//! other sites from embedding the game's sessions, not programs.

use std::str::FromStr;

use axum::http::HeaderMap;
use axum::http::header::{HOST, ORIGIN};

/// The allow-list of page origins (`scheme://host[:port]`, lower case), or `*` for any.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AllowedOrigins {
    listed: Vec<String>,
    any: bool,
}

impl FromStr for AllowedOrigins {
    type Err = String;

    /// A comma-separated list: `https://play.example.org,https://example.org:8443`, or `*`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut out = Self::default();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            if part == "*" {
                out.any = true;
                continue;
            }
            let lower = part.trim_end_matches('/').to_ascii_lowercase();
            let Some((scheme, authority)) = lower.split_once("://") else {
                return Err(format!("an origin is scheme://host[:port], not {part:?}"));
            };
            if authority.is_empty() || authority.contains('/') || scheme.is_empty() {
                return Err(format!("an origin is scheme://host[:port], not {part:?}"));
            }
            out.listed.push(normalize(scheme, authority));
        }
        Ok(out)
    }
}

/// `scheme://authority` without the scheme's default port.
fn normalize(scheme: &str, authority: &str) -> String {
    let authority = match scheme {
        "http" | "ws" => authority.strip_suffix(":80").unwrap_or(authority),
        "https" | "wss" => authority.strip_suffix(":443").unwrap_or(authority),
        _ => authority,
    };
    format!("{scheme}://{authority}")
}

/// The host of an authority (`[::1]:8080` → `[::1]`, `a.b:1` → `a.b`).
fn host_of(authority: &str) -> &str {
    if authority.starts_with('[') {
        return authority.split_inclusive(']').next().unwrap_or(authority);
    }
    authority.split(':').next().unwrap_or(authority)
}

impl AllowedOrigins {
    /// Add the origins of `other`.
    pub fn extend(&mut self, other: Self) {
        self.listed.extend(other.listed);
        self.any |= other.any;
    }

    /// Whether a request with these headers may upgrade.
    #[must_use]
    pub fn allows(&self, headers: &HeaderMap) -> bool {
        let Some(origin) = headers.get(ORIGIN) else {
            return true;
        };
        if self.any {
            return true;
        }
        let Ok(origin) = origin.to_str() else {
            return false;
        };
        let lower = origin.to_ascii_lowercase();
        let Some((scheme, authority)) = lower.split_once("://") else {
            return false; // `null` (a sandboxed or file page) or garbage
        };
        let origin = normalize(scheme, authority);
        // Same origin: the page came from the host this request is addressed to.
        if let Some(host) = headers.get(HOST).and_then(|h| h.to_str().ok()) {
            let host = host.to_ascii_lowercase();
            if normalize(scheme, &host) == origin {
                return true;
            }
        }
        if self.listed.is_empty() {
            matches!(host_of(authority), "localhost" | "127.0.0.1" | "[::1]")
        } else {
            self.listed.contains(&origin)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn req(origin: Option<&str>, host: &str) -> HeaderMap {
        let mut h = HeaderMap::new();
        h.insert(HOST, HeaderValue::from_str(host).expect("ascii"));
        if let Some(o) = origin {
            h.insert(ORIGIN, HeaderValue::from_str(o).expect("ascii"));
        }
        h
    }

    #[test]
    fn default_same_origin_and_localhost() {
        let d = AllowedOrigins::default();
        assert!(d.allows(&req(None, "game.example:8080")));
        assert!(d.allows(&req(Some("http://game.example:8080"), "game.example:8080")));
        assert!(d.allows(&req(Some("https://GAME.example"), "game.example:443")));
        assert!(d.allows(&req(Some("http://localhost:5173"), "game.example")));
        assert!(d.allows(&req(Some("http://127.0.0.1:9"), "game.example")));
        assert!(d.allows(&req(Some("http://[::1]:9"), "game.example")));
        assert!(!d.allows(&req(Some("https://evil.example"), "game.example")));
        assert!(!d.allows(&req(Some("http://localhost.evil.example"), "game.example")));
        assert!(!d.allows(&req(Some("null"), "game.example")));
        // Another port is another origin.
        assert!(!d.allows(&req(Some("http://game.example:9999"), "game.example:8080")));
    }

    #[test]
    fn a_list_replaces_localhost() {
        let l: AllowedOrigins = "https://play.example/, http://other.example:8443"
            .parse()
            .expect("parses");
        assert!(l.allows(&req(Some("https://play.example"), "10.0.0.2:8080")));
        assert!(l.allows(&req(Some("https://play.example:443"), "10.0.0.2:8080")));
        assert!(l.allows(&req(Some("http://other.example:8443"), "10.0.0.2:8080")));
        assert!(l.allows(&req(Some("http://10.0.0.2:8080"), "10.0.0.2:8080")));
        assert!(!l.allows(&req(Some("http://localhost:5173"), "10.0.0.2:8080")));
        let any: AllowedOrigins = "*".parse().expect("parses");
        assert!(any.allows(&req(Some("https://anything.example"), "x")));
        assert!("play.example".parse::<AllowedOrigins>().is_err());
        assert!("https://a.example/path".parse::<AllowedOrigins>().is_err());
    }
}
