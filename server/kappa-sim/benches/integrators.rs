//! The integrator accuracy table of GEOMETRY.md §6.5, reproduced with this crate's code: for
//! κ ∈ {−1, 0, +1} (octagon, torus, RP²) and h ∈ {1/30, 1/60, 1/120}, the energy behaviour over
//! 10⁵ steps and the position error against the exact flow at 2 s and at the end.
//!
//! Run with (from the repository root; well under a minute in release)
//! ```text
//! cargo bench -p kappa-sim --bench integrators
//! ```
//! `-- STEPS` runs another number of steps.

use std::time::Instant;

use kappa_sim::accuracy::{TABLE_STEPS, format_table, table};

fn main() {
    let steps = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<u64>().ok())
        .unwrap_or(TABLE_STEPS);
    let t = Instant::now();
    let rows = table(steps);
    print!("{}", format_table(&rows, steps));
    println!("({:.1} s)", t.elapsed().as_secs_f64());
}
