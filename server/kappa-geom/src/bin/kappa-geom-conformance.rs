//! The Rust side of the geometry conformance contract (`shared-proto/GEOMETRY-CONFORMANCE.md`):
//! one JSON query per stdin line, one JSON answer per stdout line, in order.
//!
//! Run with
//! ```text
//! echo '{"op":"distance","kappa":-1,"z1":[0.3,0.2],"z2":[-0.1,0.5]}' \
//!   | cargo run --release -q -p kappa-geom --bin kappa-geom-conformance
//! ```

use std::io::{BufRead, Write};

fn main() -> std::io::Result<()> {
    let stdin = std::io::stdin();
    let mut out = std::io::stdout().lock();
    for line in stdin.lock().lines() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let answer = kappa_geom::conformance::answer_line(&line);
        writeln!(out, "{answer}")?;
        out.flush()?;
    }
    Ok(())
}
