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
    // `cargo run` sets CARGO_MANIFEST_DIR at run time; the compile-time value is a fallback.
    let manifest = std::env::var("CARGO_MANIFEST_DIR")
        .unwrap_or_else(|_| env!("CARGO_MANIFEST_DIR").to_owned());
    let path = Path::new(&manifest).join("../..").join(TS_CONSTS_PATH);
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
