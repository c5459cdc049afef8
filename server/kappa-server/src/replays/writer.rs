//! [`ReplaySink`]: a match's handle to its replay's writer task. The game task hands it the
//! recorder's bytes after every step (a frame a second); `append` never waits: the bytes go
//! into a bounded queue of [`QUEUE_CHUNKS`] chunks, and the writer task appends each batch to
//! `<id>.kreplay` and `fsync`s it on the blocking pool, so a slow disk never stalls a tick.
//!
//! When the queue is full (the disk is slower than a frame a second), the bytes wait in the
//! sink, coalesced, and go with the next frame; past [`MAX_PENDING_BYTES`] waiting (minutes of
//! frames), the sink gives the file up: it stays the valid interrupted prefix already written,
//! a warning is logged and `kappa_replays_abandoned_total` counted, and the match plays on.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;

use tokio::sync::mpsc;
use tokio::sync::mpsc::error::TrySendError;
use tokio::task::JoinHandle;
use tracing::warn;

use super::{ReplayIndex, replay_path};
use crate::metrics::Metrics;

/// Chunks the writer may have queued (about this many seconds of frames).
pub const QUEUE_CHUNKS: usize = 16;
/// Bytes the sink holds back while the queue is full before it gives the file up.
pub const MAX_PENDING_BYTES: usize = 1 << 20;

/// Why a replay file was not completed.
#[derive(Debug)]
pub enum SinkError {
    /// The disk did not keep up; the file was given up.
    Abandoned,
    /// Creating, writing or syncing the file failed.
    Io(std::io::Error),
}

impl std::fmt::Display for SinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Abandoned => write!(f, "the disk did not keep up: replay file given up"),
            Self::Io(e) => write!(f, "{e}"),
        }
    }
}

/// A match's replay file being written (see the module doc).
pub struct ReplaySink {
    id: String,
    tx: Option<mpsc::Sender<Vec<u8>>>,
    pending: Vec<u8>,
    abandoned: bool,
    task: JoinHandle<std::io::Result<u64>>,
    metrics: Metrics,
}

impl ReplaySink {
    /// Register `<id>.kreplay` as being written in `index` and start its writer task (on the
    /// current runtime; the file is created with the first bytes).
    #[must_use]
    pub fn open(index: &Arc<ReplayIndex>, id: &str, metrics: Metrics) -> Self {
        index.begin(id);
        let (tx, rx) = mpsc::channel(QUEUE_CHUNKS);
        let path = replay_path(index.dir(), id);
        let task = tokio::spawn(write_all(path, rx));
        Self {
            id: id.to_owned(),
            tx: Some(tx),
            pending: Vec::new(),
            abandoned: false,
            task,
            metrics,
        }
    }

    /// Queue `bytes` (the recorder's output since the last call; usually empty). Never waits.
    pub fn append(&mut self, bytes: Vec<u8>) {
        if self.abandoned || (bytes.is_empty() && self.pending.is_empty()) {
            return;
        }
        let Some(tx) = &self.tx else { return };
        let chunk = if self.pending.is_empty() {
            bytes
        } else {
            let mut p = std::mem::take(&mut self.pending);
            p.extend_from_slice(&bytes);
            p
        };
        match tx.try_send(chunk) {
            Ok(()) => {}
            Err(TrySendError::Full(chunk)) => {
                self.pending = chunk;
                if self.pending.len() > MAX_PENDING_BYTES {
                    warn!(match_id = %self.id, pending = self.pending.len(),
                          "replay writer too slow: the file stays interrupted at its last frame");
                    self.give_up();
                }
            }
            // The writer failed (it logs why when the match ends).
            Err(TrySendError::Closed(_)) => self.give_up(),
        }
    }

    fn give_up(&mut self) {
        self.abandoned = true;
        self.pending = Vec::new();
        self.tx = None;
        self.metrics.replays_abandoned.inc();
    }

    /// Append the last bytes (the end frame), wait for the writer and return the file's size.
    ///
    /// # Errors
    /// [`SinkError`]: the file was given up or could not be written; it holds what was written
    /// (an interrupted replay, or nothing).
    pub async fn finish(mut self, tail: Vec<u8>) -> Result<u64, SinkError> {
        if !self.abandoned
            && let Some(tx) = self.tx.take()
        {
            let mut last = std::mem::take(&mut self.pending);
            last.extend_from_slice(&tail);
            // At the end, waiting for room is fine: the match no longer ticks.
            if !last.is_empty() {
                let _ = tx.send(last).await;
            }
        }
        self.tx = None;
        let written = match (&mut self.task).await {
            Ok(r) => r.map_err(SinkError::Io),
            Err(e) => Err(SinkError::Io(std::io::Error::other(e))),
        };
        if self.abandoned {
            return Err(SinkError::Abandoned);
        }
        written
    }
}

/// The writer task: append every batch of queued chunks and `fsync`, on the blocking pool;
/// the bytes written, or the first error (then it stops, and the file keeps what it had).
async fn write_all(path: PathBuf, mut rx: mpsc::Receiver<Vec<u8>>) -> std::io::Result<u64> {
    let mut file: Option<std::fs::File> = None;
    let mut written = 0u64;
    while let Some(mut batch) = rx.recv().await {
        while let Ok(more) = rx.try_recv() {
            batch.extend_from_slice(&more);
        }
        let f = file.take();
        let p = path.clone();
        let n = batch.len() as u64;
        let f = tokio::task::spawn_blocking(move || -> std::io::Result<std::fs::File> {
            let mut f = match f {
                Some(f) => f,
                None => {
                    if let Some(dir) = p.parent() {
                        std::fs::create_dir_all(dir)?;
                    }
                    std::fs::File::create(&p)?
                }
            };
            f.write_all(&batch)?;
            f.sync_data()?;
            Ok(f)
        })
        .await
        .map_err(std::io::Error::other)??;
        file = Some(f);
        written += n;
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    //! The sink against a disk that stalls (a FIFO nobody reads: opening it for writing blocks)
    //! and one that fails (the data directory is a file).

    use super::*;
    use crate::replays::Retention;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("kappa-sink-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let _ = std::fs::remove_file(&d);
        d
    }

    fn metrics() -> Metrics {
        Metrics::register(&mut prometheus_client::registry::Registry::default())
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_stalled_disk_never_blocks_append_and_the_file_is_given_up() {
        let dir = temp("stall");
        std::fs::create_dir_all(&dir).expect("temp dir");
        let index = Arc::new(ReplayIndex::open(&dir, Retention::default()));
        let fifo = replay_path(&dir, "stall");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo runs");
        assert!(made.success());
        let m = metrics();
        let mut sink = ReplaySink::open(&index, "stall", m.clone());
        let mut unstick = Unstick(Some(fifo.clone()));
        let chunk = 1024;
        // The writer takes the first chunk and gets stuck opening the file. (Flooding before it
        // has taken anything let it drain the queue once, late, with a coalesced chunk, so the
        // bound was not reached.)
        sink.append(vec![7; chunk]);
        for _ in 0..500 {
            if sink
                .tx
                .as_ref()
                .is_some_and(|tx| tx.capacity() == QUEUE_CHUNKS)
            {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(10)).await;
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
        // Every append now returns at once (the test would hang otherwise) until the held-back
        // bytes pass the bound.
        for _ in 0..(MAX_PENDING_BYTES / chunk + QUEUE_CHUNKS + 64) {
            sink.append(vec![7; chunk]);
        }
        assert_eq!(m.replays_abandoned.get(), 1);
        assert!(index.is_writing("stall"));
        // The disk comes back: the writer's first write goes through (then a FIFO refuses
        // its fsync, and the writer stops); the held-back megabyte is never written.
        let reader = std::thread::spawn(move || std::fs::read(&fifo).map(|b| b.len()));
        assert!(matches!(
            sink.finish(Vec::new()).await,
            Err(SinkError::Abandoned)
        ));
        unstick.0 = None;
        let got = reader.join().expect("reader").expect("read");
        assert!(got >= chunk && got < MAX_PENDING_BYTES, "{got}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// On a failed assertion, opens the FIFO for reading from a detached thread, so that the
    /// writer stuck opening it gets on (and the runtime's drop, which waits for the blocking
    /// pool, does not hang the test instead of failing it).
    struct Unstick(Option<PathBuf>);

    impl Drop for Unstick {
        fn drop(&mut self) {
            if let Some(p) = self.0.take() {
                std::thread::spawn(move || std::fs::read(p));
            }
        }
    }

    #[tokio::test]
    async fn a_failing_disk_is_an_error_not_a_panic() {
        let dir = temp("fail");
        std::fs::write(&dir, "a file, not a directory").expect("temp file");
        let index = Arc::new(ReplayIndex::open(&dir, Retention::default()));
        let mut sink = ReplaySink::open(&index, "x", metrics());
        sink.append(vec![1; 64]);
        let r = sink.finish(vec![2; 64]).await;
        assert!(matches!(r, Err(SinkError::Io(_))), "{r:?}");
        let _ = std::fs::remove_file(&dir);
    }
}
