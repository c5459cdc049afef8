//! `kappa-bench-link`: the standard match over emulated lossy, delayed links.
//!
//! Run with (as root; `make bench-link` does this)
//! ```text
//! cargo build --release -p kappa-server -p kappa-bot && npm run build -w client
//! target/release/kappa-bench-link --duration 8s --out target/bench-link
//! ```
//! For each cell of `--rtt` × `--loss` × `--jitter` × `--transport` it builds a kappa-link
//! link between two fresh network namespaces, starts `kappa-server` (next to itself) in one and
//! the bots and (unless `--browser off`) one headless Chromium player (tests/e2e/link-player.mts,
//! run from the repository root) in the other, plays, drains the server and re-runs the replay. It prints a table
//! and writes `report.json` and `gap-p99.svg` to `--out`. Exit status 0, or 2 when the run
//! could not be carried out (not root, no `/dev/net/tun`, a cell failed).

use clap::Parser;
use kappa_bot::linkbench::{LinkBenchArgs, run, table};
use tracing_subscriber::EnvFilter;

fn main() -> std::process::ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = LinkBenchArgs::parse();
    match run(&args) {
        Ok(cells) => {
            print!("{}", table::table(&cells));
            println!(
                "report: {}, chart: {}",
                args.out.join("report.json").display(),
                args.out.join("gap-p99.svg").display()
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("kappa-bench-link: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
