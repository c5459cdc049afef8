//! Writes the TypeScript protocol constants (`shared-proto/ts/src/consts.generated.ts`) from
//! `shared-proto/rust/src/consts.rs`, so every constant has one home (STYLE.md 12).
//!
//! Run with (from the repository root)
//! ```text
//! cargo run -q -p kappa-proto --bin kappa-proto-codegen            # write
//! cargo run -q -p kappa-proto --bin kappa-proto-codegen -- --check # fail if stale (CI)
//! ```

use std::path::Path;
use std::process::ExitCode;

use kappa_proto::consts::{TS_CONSTS_PATH, consts_ts};

fn main() -> ExitCode {
    let check = std::env::args().any(|a| a == "--check");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(TS_CONSTS_PATH);
    let content = consts_ts();
    if check {
        match std::fs::read_to_string(&path) {
            Ok(old) if old == content => ExitCode::SUCCESS,
            Ok(_) => {
                eprintln!(
                    "kappa-proto-codegen: {} is stale: run `make codegen`",
                    path.display()
                );
                ExitCode::FAILURE
            }
            Err(e) => {
                eprintln!("kappa-proto-codegen: {}: cannot read: {e}", path.display());
                ExitCode::FAILURE
            }
        }
    } else {
        let written = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(&path, content));
        match written {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("kappa-proto-codegen: {}: cannot write: {e}", path.display());
                ExitCode::FAILURE
            }
        }
    }
}
