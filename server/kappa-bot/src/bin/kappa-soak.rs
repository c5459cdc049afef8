//! `kappa-soak`: bounded load and soak test of kappa-server with headless bots.
//!
//! Run with
//! ```text
//! cargo build --release -p kappa-server -p kappa-bot
//! target/release/kappa-soak --matches 3 --bots-per-match 4 --spectators 8 --duration 60s \
//!     --surface all --out target/soak
//! ```
//! It starts `target/release/kappa-server` (next to itself) on 127.0.0.1 with a free port and a
//! temporary data directory, runs the load for `--duration`, SIGTERMs the server, re-runs every
//! replay, and writes `report.json`, `chart.svg` and `server.log` to `--out`. Exit status: 0 when
//! every threshold passed, 1 when one failed, 2 when the run could not be carried out.
//! `--help` lists every option and threshold with its default.

use clap::Parser;
use kappa_bot::soak::{SoakArgs, run};
use tracing_subscriber::EnvFilter;

fn main() -> std::process::ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = SoakArgs::parse();
    if let Some(path) = &args.render_chart {
        return match kappa_bot::soak::render_chart(path, &args) {
            Ok(_) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("kappa-soak: {e:#}");
                std::process::ExitCode::from(2)
            }
        };
    }
    // One worker thread for the bots: the server child gets the other core.
    let rt = match tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("kappa-soak: no tokio runtime: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    match rt.block_on(run(&args)) {
        Ok(report) => {
            print!("{}", report.summary());
            if report.pass {
                std::process::ExitCode::SUCCESS
            } else {
                std::process::ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("kappa-soak: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
