//! `GET /api/replays` (the listed replays, newest first, paged with `?page=` from 0 and
//! `?limit=` up to [`MAX_PAGE`]) and `GET /api/replays/{id}` (the file, as an attachment).
//! Both take a lobby-read token of the client. An id outside the id charset, or not listed
//! (unknown, removed, or still being written), is 404: the path is never built from anything
//! but a listed id.

use std::time::Instant;

use axum::Extension;
use axum::Json;
use axum::extract::{Path, Query, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use tracing::warn;

use super::{ReplayMeta, valid_id};
use crate::edge::serve::Peer;
use crate::{AppState, error};

/// Default `limit`.
pub const DEFAULT_PAGE: usize = 20;
/// Largest `limit`.
pub const MAX_PAGE: usize = 100;

/// The list's query.
#[derive(Debug, Deserialize)]
pub struct ReplaysQuery {
    /// Page number, from 0.
    pub page: Option<usize>,
    /// Entries per page (1…[`MAX_PAGE`], default [`DEFAULT_PAGE`]).
    pub limit: Option<usize>,
}

/// The list's body.
#[derive(Debug, Serialize)]
pub struct ReplayPage {
    /// This page's entries, newest first.
    pub replays: Vec<ReplayMeta>,
    /// The page number.
    pub page: usize,
    /// Entries per page.
    pub limit: usize,
    /// Listed replays in all.
    pub total: usize,
}

/// `GET /api/replays`.
pub async fn list(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    query: Result<Query<ReplaysQuery>, axum::extract::rejection::QueryRejection>,
) -> Response {
    let client = state.client(peer.as_deref(), &headers);
    if let Err(r) = state.clients.take_lobby(client, Instant::now()) {
        return state.refuse(client, r);
    }
    let Ok(Query(q)) = query else {
        return error(
            StatusCode::BAD_REQUEST,
            "page and limit must be non-negative integers",
        );
    };
    let page = q.page.unwrap_or(0);
    let limit = q.limit.unwrap_or(DEFAULT_PAGE);
    if !(1..=MAX_PAGE).contains(&limit) {
        return error(StatusCode::BAD_REQUEST, "limit must be in 1..=100");
    }
    let (replays, total) = state.replays.page(page, limit);
    Json(ReplayPage {
        replays,
        page,
        limit,
        total,
    })
    .into_response()
}

/// `GET /api/replays/{id}`.
pub async fn download(
    State(state): State<AppState>,
    peer: Option<Extension<Peer>>,
    headers: HeaderMap,
    Path(id): Path<String>,
) -> Response {
    let client = state.client(peer.as_deref(), &headers);
    if let Err(r) = state.clients.take_lobby(client, Instant::now()) {
        return state.refuse(client, r);
    }
    let not_found = || error(StatusCode::NOT_FOUND, "no such replay");
    if !valid_id(&id) {
        return not_found();
    }
    let Some((meta, path)) = state.replays.get(&id) else {
        return not_found();
    };
    let bytes = match tokio::fs::read(&path).await {
        Ok(b) => b,
        Err(e) => {
            warn!(path = %path.display(), error = %e, "listed replay unreadable");
            return not_found();
        }
    };
    let mut resp = bytes.into_response();
    let h = resp.headers_mut();
    h.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/octet-stream"),
    );
    // The name is built from the charset-checked id, a surface name and digits only.
    if let Ok(v) = HeaderValue::from_str(&format!(
        "attachment; filename=\"{}\"",
        meta.download_name()
    )) {
        h.insert(header::CONTENT_DISPOSITION, v);
    }
    resp
}
