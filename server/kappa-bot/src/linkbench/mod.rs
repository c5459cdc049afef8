//! The link bench (`kappa-bench-link`, `make bench-link`): a standard match — player bots and
//! spectator bots over the real protocol — through the userspace link emulator (`kappa-link`)
//! for each cell of the grid round trip × loss × jitter × transport, with the figures a player
//! feels ([`crate::feel`]) per cell, a table, `report.json` and an SVG chart of the snapshot
//! gap p99 against loss per transport.
//!
//! `anyhow` is used here: this is the edge where a failure ends the run and is shown to a person.
//!
//! - [`args`]: [`LinkBenchArgs`], [`Transport`] and [`BrowserMode`].
//! - [`browser`]: the cell's headless Chromium player (tests/e2e/link-player.mts in side B) and
//!   its [`browser::BrowserCell`]: held frames, gap p50/p99/max, transport used, RTT, fps.
//! - [`cell`]: [`cell::run_cell`] — the link, the server in side A, the bots in side B, the
//!   replay check; [`CellFigures`].
//! - [`table`]: the printed table and the chart's panels.
//! - this file: [`run`], the grid in order and its outputs.

pub mod args;
pub mod browser;
pub mod cell;
pub mod table;

use anyhow::Context;

pub use args::{BrowserMode, LinkBenchArgs, Transport};
pub use cell::{CellFigures, CellSpec};

/// Run every cell, print the table, write `report.json` and `gap-p99.svg` to `--out`.
///
/// # Errors
/// The emulator cannot run here (not root, no TUN), or a cell could not be carried out.
pub fn run(args: &LinkBenchArgs) -> anyhow::Result<Vec<CellFigures>> {
    kappa_link::check_supported().map_err(|e| anyhow::anyhow!("{e}"))?;
    if args.browser == BrowserMode::On {
        browser::check(&args.browser_script, &args.static_dir)?;
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("create {}", args.out.display()))?;
    let mut cells = Vec::new();
    let mut index = 0u64;
    for &transport in &args.transport {
        for rtt in &args.rtt {
            for jitter in &args.jitter {
                for &loss in &args.loss {
                    let spec = CellSpec {
                        rtt_ms: rtt.as_secs_f64() * 1e3,
                        loss,
                        jitter_ms: jitter.as_secs_f64() * 1e3,
                        transport,
                    };
                    let started = std::time::Instant::now();
                    let c = cell::run_cell(args, spec, index)
                        .with_context(|| format!("cell {spec:?}"))?;
                    eprintln!(
                        "cell {index}: {} RTT {:.0} ms loss {:.0} % jitter {:.0} ms: gap p99 {:?} ms, held {:?}, desyncs {}{} ({:.1} s)",
                        transport.as_str(),
                        spec.rtt_ms,
                        loss * 100.0,
                        spec.jitter_ms,
                        c.players.gap_p99_ms,
                        c.players.held_fraction,
                        c.desyncs,
                        table::browser_note(c.browser.as_ref()),
                        started.elapsed().as_secs_f64()
                    );
                    cells.push(c);
                    index += 1;
                }
            }
        }
    }
    let json = serde_json::to_string_pretty(&cells)?;
    std::fs::write(args.out.join("report.json"), json)?;
    let svg = crate::report::link_chart::link_chart_svg(
        &format!(
            "kappa-bench-link: {} players + {} spectators, {:.0} s per cell",
            args.players,
            args.spectators,
            args.duration.as_secs_f64()
        ),
        &table::chart_panels(&cells),
        "%",
        "ms",
    );
    std::fs::write(args.out.join("gap-p99.svg"), svg)?;
    Ok(cells)
}
