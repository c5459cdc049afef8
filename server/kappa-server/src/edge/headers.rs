//! Response headers at the edge: the security headers on every response (a
//! Content-Security-Policy that allows exactly what the client uses, nosniff, no referrer,
//! same-origin opener), and the static client's own router: long cache lifetimes for Vite's
//! hashed `/assets/*`, `no-cache` for `index.html` (and the SPA fallback), gzip/brotli for text.
//!
//! What the client needs (client/index.html, client/src): its own module scripts and one
//! stylesheet, both under `/assets/`; a `data:` SVG favicon; `fetch` to `/api/*` and a WebSocket
//! to `/ws/*` on the page's own host. It sets styles only through the CSSOM (`element.style.x`),
//! which `style-src` does not govern, uses no WebAssembly (so no `'wasm-unsafe-eval'`), no
//! workers, fonts or frames.

use std::path::Path;

use axum::Router;
use axum::extract::Request;
use axum::http::{HeaderMap, HeaderValue, header};
use axum::middleware::{self, Next};
use axum::response::Response;
use tower_http::compression::CompressionLayer;
use tower_http::services::{ServeDir, ServeFile};

/// `Cache-Control` of Vite's content-hashed files: a year, never revalidated.
pub const HASHED_ASSET_CACHE: &str = "public, max-age=31536000, immutable";
/// `Cache-Control` of everything else the static client serves (`index.html` names the hashed
/// files of the current build, so it is revalidated on every load).
pub const NO_CACHE: &str = "no-cache";
/// The folder of Vite's hashed build output.
const HASHED_PREFIX: &str = "/assets/";

/// The Content-Security-Policy for a request addressed to `host` (its `Host` header): the
/// WebSocket origin is the page's own host (`'self'` does not cover `ws:` in every browser);
/// with WebTransport on UDP port `wt_port`, `https://` that host name on that port too.
/// `'wasm-unsafe-eval'` lets the page compile WebAssembly (the replay viewer's engine, served
/// from `'self'`) and nothing else: JavaScript `eval` stays refused.
#[must_use]
pub fn content_security_policy(host: Option<&str>, wt_port: Option<u16>) -> String {
    let host = host.filter(|h| {
        !h.is_empty()
            && h.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b".-:[]".contains(&b))
    });
    let mut ws = host
        .map(|h| format!(" ws://{h} wss://{h}"))
        .unwrap_or_default();
    if let (Some(h), Some(port)) = (host, wt_port) {
        // The host name without the HTTP port (`[v6]:port`, `name:port`).
        let name = match h.rsplit_once(':') {
            Some((n, p)) if p.bytes().all(|b| b.is_ascii_digit()) && !n.ends_with(':') => n,
            _ => h,
        };
        ws.push_str(&format!(" https://{name}:{port}"));
    }
    format!(
        "default-src 'self'; script-src 'self' 'wasm-unsafe-eval'; style-src 'self'; img-src 'self' data:; \
         connect-src 'self'{ws}; object-src 'none'; base-uri 'none'; form-action 'self'; \
         frame-ancestors 'none'"
    )
}

/// Middleware: the security headers on every response.
pub async fn security_headers(
    axum::extract::State(state): axum::extract::State<crate::AppState>,
    req: Request,
    next: Next,
) -> Response {
    let wt_port = state.webtransport.get().map(|i| i.port);
    let csp = content_security_policy(
        req.headers()
            .get(header::HOST)
            .and_then(|h| h.to_str().ok()),
        wt_port,
    );
    let mut resp = next.run(req).await;
    let h = resp.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&csp) {
        h.insert(header::CONTENT_SECURITY_POLICY, v);
    }
    set_security(h);
    resp
}

fn set_security(h: &mut HeaderMap) {
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    // Join links carry the match id: never hand them to another site.
    h.insert(
        header::REFERRER_POLICY,
        HeaderValue::from_static("no-referrer"),
    );
    h.insert(
        "cross-origin-opener-policy",
        HeaderValue::from_static("same-origin"),
    );
    h.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
}

/// Middleware of the static client: `Cache-Control` by path.
async fn cache_control(req: Request, next: Next) -> Response {
    let hashed = req.uri().path().starts_with(HASHED_PREFIX);
    let mut resp = next.run(req).await;
    // A missing asset gets the SPA's index.html: that must not be cached for a year.
    let html = resp
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|t| t.starts_with("text/html"));
    let value = if hashed && resp.status().is_success() && !html {
        HASHED_ASSET_CACHE
    } else {
        NO_CACHE
    };
    resp.headers_mut()
        .insert(header::CACHE_CONTROL, HeaderValue::from_static(value));
    resp
}

/// The built client in `dir`, with `index.html` for every path it does not have (the SPA's
/// routes), its cache headers and compression (tower-http's default predicate: not for images,
/// or bodies under 32 bytes).
pub fn static_client(dir: &Path) -> Router {
    let index = dir.join("index.html");
    Router::new()
        .fallback_service(ServeDir::new(dir).fallback(ServeFile::new(index)))
        .layer(CompressionLayer::new())
        .layer(middleware::from_fn(cache_control))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csp_names_the_hosts_websocket_only_when_it_is_a_host() {
        let p = content_security_policy(Some("play.example:8080"), None);
        assert!(
            p.contains("connect-src 'self' ws://play.example:8080 wss://play.example:8080;"),
            "{p}"
        );
        assert!(
            p.contains("script-src 'self' 'wasm-unsafe-eval';")
                && !p.replace("'wasm-unsafe-eval'", "").contains("unsafe"),
            "{p}"
        );
        let bad = content_security_policy(Some("x; script-src *"), Some(8443));
        assert!(bad.contains("connect-src 'self';"), "{bad}");
        assert_eq!(content_security_policy(None, Some(8443)), bad);
        // With WebTransport: its port on the page's host name.
        let wt = content_security_policy(Some("play.example:8080"), Some(8443));
        assert!(
            wt.contains("wss://play.example:8080 https://play.example:8443;"),
            "{wt}"
        );
        let v6 = content_security_policy(Some("[::1]:8080"), Some(8443));
        assert!(v6.contains(" https://[::1]:8443;"), "{v6}");
    }
}
