//! The WebSocket transport: one message per binary frame on one TCP stream, which delivers in
//! order (so a delta may use the last snapshot handed to it as its baseline, SPEC §4.2).

use axum::extract::ws::{CloseFrame, Message, WebSocket};
use bytes::Bytes;
use futures_util::stream::{SplitSink, SplitStream};
use futures_util::{SinkExt, StreamExt};
use kappa_proto::consts::{ERR_BAD_MESSAGE, ERR_OVERSIZE};

use super::{Inbound, Incoming, Outbound, Violation};

/// A WebSocket split into the session's two halves.
#[must_use]
pub fn split(socket: WebSocket) -> (WsIn, WsOut) {
    let (sink, stream) = socket.split();
    (WsIn(stream), WsOut(sink))
}

/// The reading half.
pub struct WsIn(SplitStream<WebSocket>);

/// The writing half.
pub struct WsOut(SplitSink<WebSocket, Message>);

/// A WebSocket-level failure. The transport refuses frames beyond its limit before buffering
/// them, and says so only in its message ("Space limit exceeded: Message too long: …"): that is
/// `OVERSIZE`, anything else `BAD_MESSAGE`.
fn violation(e: &axum::Error) -> Violation {
    let text = e.to_string();
    let code = if text.contains("too long") || text.contains("Space limit") {
        ERR_OVERSIZE
    } else {
        ERR_BAD_MESSAGE
    };
    Violation::new(code, format!("websocket: {text}"))
}

impl Inbound for WsIn {
    async fn next(&mut self) -> Result<Option<Incoming>, Violation> {
        match self.0.next().await {
            Some(Ok(Message::Close(_))) | None => Ok(None),
            Some(Ok(Message::Binary(b))) => Ok(Some(Incoming::Binary(b))),
            Some(Ok(Message::Text(_))) => Ok(Some(Incoming::Text)),
            Some(Ok(_)) => Ok(Some(Incoming::Control)),
            Some(Err(e)) => Err(violation(&e)),
        }
    }
}

fn close_frame(code: u16) -> CloseFrame {
    CloseFrame {
        // 1008 "policy violation" for protocol errors, 1000 for kicks.
        code: if code < 100 { 1008 } else { 1000 },
        reason: "".into(),
    }
}

impl Outbound for WsOut {
    async fn control(&mut self, msg: Bytes) -> bool {
        self.0.feed(Message::Binary(msg)).await.is_ok()
    }

    async fn snapshot(&mut self, part: Bytes) -> bool {
        self.0.feed(Message::Binary(part)).await.is_ok()
    }

    async fn flush(&mut self) -> bool {
        self.0.flush().await.is_ok()
    }

    async fn finish(mut self, last: Option<(Bytes, u16)>) {
        if let Some((msg, code)) = last {
            let _ = self.0.send(Message::Binary(msg)).await;
            let _ = self.0.send(Message::Close(Some(close_frame(code)))).await;
        }
        let _ = self.0.close().await;
    }
}
