//! A session's [`Closer`]: ends it with a last message (a `Kick` or an `Error`) that the writer
//! sends after whatever is queued, then a close frame. The match, the reader and the writer all
//! hold one; the reader and the writer wait on it ([`Closer::closed`], one slot per [`Side`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::task::Poll;

use bytes::Bytes;
use futures_util::task::AtomicWaker;

/// Ends a session with a last message (a `Kick` or an `Error`): the writer sends it, whatever
/// is queued before it, then a close frame.
///
/// The session's reader and writer each wait on it in every wake-up (30 or more a second per
/// client), so waiting is an atomic flag and one [`AtomicWaker`] per side — no lock.
#[derive(Clone, Debug, Default)]
pub struct Closer {
    inner: Arc<CloserInner>,
}

#[derive(Debug, Default)]
struct CloserInner {
    closed: AtomicBool,
    last: Mutex<Option<Bytes>>,
    wakers: [AtomicWaker; 2],
}

/// Which side of a session waits on a [`Closer`] (each has its own wake-up slot).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The task reading the client's messages.
    Reader,
    /// The task writing to the client.
    Writer,
}

impl Closer {
    /// Close after sending `msg` (the first last message wins).
    pub fn close_with(&self, msg: Bytes) {
        // Never poisoned: the lock guards one Option assignment.
        let mut last = self.inner.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.is_none() {
            *last = Some(msg);
        }
        drop(last);
        self.close();
    }

    /// Close without a last message.
    pub fn close(&self) {
        self.inner.closed.store(true, Ordering::Release);
        for w in &self.inner.wakers {
            w.wake();
        }
    }

    /// Whether closing has started.
    pub fn is_closed(&self) -> bool {
        self.inner.closed.load(Ordering::Acquire)
    }

    /// Resolves once closing has started. One task per side may wait at a time.
    pub async fn closed(&self, side: Side) {
        let waker = &self.inner.wakers[side as usize];
        std::future::poll_fn(|cx| {
            if self.is_closed() {
                return Poll::Ready(());
            }
            waker.register(cx.waker());
            // Closed between the check and the registration: its wake may have missed us.
            if self.is_closed() {
                Poll::Ready(())
            } else {
                Poll::Pending
            }
        })
        .await;
    }

    /// The last message, taken.
    pub fn take_last(&self) -> Option<Bytes> {
        self.inner
            .last
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
    }
}
