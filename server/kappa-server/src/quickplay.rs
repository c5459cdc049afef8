//! `POST /api/quickplay`: one button to play. Joins the fullest open public match (of the
//! requested surface, if any) or, when none is open, hosts a public one with the default options.
//!
//! Limits: every quick play is a lobby read (`lobby_polling`); only one that hosts also takes a
//! match creation (`match_creation`) and counts among the client's open matches.
//!
//! Concurrency: the choice and the hosting happen under [`crate::Shared::quickplay`], and each
//! player sent to a match holds a slot there until its session opens (or
//! [`crate::registry::HAND_OUT_HOLD`] passes). So quick plays arriving together fill one match
//! before a second is hosted: two at the same instant end in one match.

use std::time::Instant;

use axum::body::Bytes;
use axum::extract::State;
use axum::extract::rejection::BytesRejection;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use kappa_geom::SurfaceKind;

use crate::edge::serve::Peer;
use crate::options::{Created, Hosting, QuickPlay, parse_surface};
use crate::{AppState, body_rejected, error, host_match, refused_answer, shutting_down};

/// The surface a quick play hosts on when the request names none.
pub const DEFAULT_SURFACE: SurfaceKind = SurfaceKind::Torus;

/// The handler: 200 with the found match, 201 with the hosted one (both as `POST /api/matches`
/// answers), 400 for a bad body, 429/503 as for hosting.
pub async fn quickplay(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Response {
    if let Some(r) = shutting_down(&state) {
        return r;
    }
    let client = state.client(peer.as_deref(), &headers);
    if let Err(r) = state.clients.take_lobby(client, Instant::now()) {
        return state.refuse(client, r);
    }
    let body = match body {
        Ok(b) => b,
        Err(e) => return body_rejected(&state, client, e.status(), &e.body_text()),
    };
    let req = match parse_body(&body) {
        Ok(q) => q,
        Err(e) => return error(StatusCode::BAD_REQUEST, &e),
    };
    let surface = match req.surface.as_deref().map(parse_surface).transpose() {
        Ok(s) => s,
        Err(e) => return error(StatusCode::BAD_REQUEST, &e),
    };
    // Never poisoned in a way that matters: the guard protects no data, only the order.
    let _one_at_a_time = state.quickplay.lock().unwrap_or_else(|e| e.into_inner());
    let now = Instant::now();
    if let Some(entry) = state.registry.fullest_open(surface, now) {
        entry.hand_out(now);
        return (StatusCode::OK, Json(Created::of(&entry))).into_response();
    }
    if let Err(r) = state.clients.take_create(client, now) {
        return state.refuse(client, r);
    }
    match host_match(
        &state,
        client,
        Hosting::quick(surface.unwrap_or(DEFAULT_SURFACE)),
    ) {
        Ok(entry) => {
            entry.hand_out(now);
            (StatusCode::CREATED, Json(Created::of(&entry))).into_response()
        }
        Err(refused) => refused_answer(&state, client, refused),
    }
}

/// The optional JSON body: empty (or only whitespace) means no preference.
fn parse_body(body: &[u8]) -> Result<QuickPlay, String> {
    if body.iter().all(u8::is_ascii_whitespace) {
        return Ok(QuickPlay::default());
    }
    serde_json::from_slice(body).map_err(|e| format!("bad quick play body: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_body_is_optional() {
        assert!(parse_body(b"").expect("empty").surface.is_none());
        assert!(parse_body(b" \n").expect("blank").surface.is_none());
        assert!(parse_body(b"{}").expect("no surface").surface.is_none());
        let q = parse_body(br#"{"surface":"genus2"}"#).expect("surface");
        assert_eq!(q.surface.as_deref(), Some("genus2"));
        assert!(
            parse_body(br#"{"surfce":"genus2"}"#).is_err(),
            "unknown fields refused"
        );
        assert!(parse_body(b"[").is_err());
    }
}
