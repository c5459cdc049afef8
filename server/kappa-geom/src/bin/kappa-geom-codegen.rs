//! Writes the files generated from the kernel's surface data (one home per constant).
//!
//! Run with (from the repository root)
//! ```text
//! cargo run -q -p kappa-geom --bin kappa-geom-codegen            # write
//! cargo run -q -p kappa-geom --bin kappa-geom-codegen -- --check # fail if stale (CI)
//! ```

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let check = std::env::args().any(|a| a == "--check");
    // `cargo run` sets CARGO_MANIFEST_DIR at run time; the compile-time value is only a
    // fallback (a binary reused from another checkout would otherwise write there).
    let manifest = std::env::var("CARGO_MANIFEST_DIR")
        .unwrap_or_else(|_| env!("CARGO_MANIFEST_DIR").to_owned());
    let root = Path::new(&manifest).join("../..");
    let files = [(
        root.join("client/src/geom/surfaces.generated.ts"),
        kappa_geom::generated::surfaces_ts(),
    )];
    let mut ok = true;
    for (path, content) in &files {
        if let Err(e) = kappa_geom::generated::write_or_check(path, content, check) {
            eprintln!("kappa-geom-codegen: {e}");
            ok = false;
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
