//! `kappa-replay-hashes FILE…`: re-run each replay natively with `Replay::play_with` and print
//! one JSON object per file: `{"file":…,"surface":…,"ticks":…,"final":"hex","hashes":[[tick,
//! "hex"],…]}` (the state hash after every 60th step and at the end). The WASM engine's
//! bit-exactness test compares its own hashes with these. Exit status 1 for an unreadable file.

use std::process::ExitCode;

use kappa_sim::Replay;
use kappa_sim::config::TICKS_PER_SECOND;

fn main() -> ExitCode {
    let files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        eprintln!("usage: kappa-replay-hashes FILE.kreplay…");
        return ExitCode::from(2);
    }
    for file in files {
        let replay = match std::fs::read(&file)
            .map_err(|e| e.to_string())
            .and_then(|b| Replay::from_bytes(&b).map_err(|e| e.to_string()))
        {
            Ok(r) => r,
            Err(e) => {
                eprintln!("kappa-replay-hashes: {file}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let mut hashes = Vec::new();
        let world = replay.play_with(|w, _| {
            if w.tick().is_multiple_of(u64::from(TICKS_PER_SECOND)) {
                hashes.push(format!("[{},\"{:016x}\"]", w.tick(), w.state_hash()));
            }
        });
        let world = match world {
            Ok(w) => w,
            Err(e) => {
                eprintln!("kappa-replay-hashes: {file}: {e}");
                return ExitCode::FAILURE;
            }
        };
        println!(
            "{{\"file\":{file:?},\"surface\":\"{}\",\"ticks\":{},\"final\":\"{:016x}\",\"hashes\":[{}]}}",
            replay.config.surface,
            replay.ticks,
            world.state_hash(),
            hashes.join(",")
        );
    }
    ExitCode::SUCCESS
}
