//! The link bench's outputs: [`table`] (the text table it prints, one row per cell, the
//! Chromium player's columns last, and a note under it per cell whose browser had a problem),
//! [`browser_note`] (the progress line's), and
//! [`chart_panels`] (gap p99 against loss, a panel per transport, a line per round trip and
//! jitter) for [`crate::report::link_chart::link_chart_svg`].

use std::fmt::Write as _;

use super::browser::BrowserCell;
use super::cell::CellFigures;
use crate::report::link_chart::{ChartPanel, Series};

fn f(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.digits$}"))
}

/// The table: per cell the players' gap p50/p99/max, held frames, correction p99,
/// input-to-effect p50/p99, bytes/s per player and per spectator, the spectators' gap p99 and
/// held frames, desyncs, the loss the link measured; then the Chromium player's transport used,
/// held frames, gap p99 and frames per second (`off`: `--browser off`; `FAILED`: see the note).
#[must_use]
pub fn table(cells: &[CellFigures]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| tr | RTT ms | loss % | jit ms | gap p50/p99/max ms | held % | corr p99 m | in→eff p50/p99 ms | kbit/s pl | spec gap p99 ms | spec held % | kbit/s spec | desync | fail | link loss ↓/↑ % | br tr | br held % | br gap p99 ms | br fps |"
    );
    let _ = writeln!(
        s,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut notes = Vec::new();
    for c in cells {
        let p = &c.players;
        let sp = &c.spectators;
        let _ = writeln!(
            s,
            "| {} | {:.0} | {:.0} | {:.0} | {}/{}/{} | {} | {} | {}/{} | {:.1} | {} | {} | {:.1} | {} | {} | {:.2}/{:.2} | {} |",
            c.spec.transport.as_str(),
            c.spec.rtt_ms,
            c.spec.loss * 100.0,
            c.spec.jitter_ms,
            f(p.gap_p50_ms, 0),
            f(p.gap_p99_ms, 0),
            f(p.gap_max_ms, 0),
            f(p.held_fraction.map(|h| h * 100.0), 2),
            // Metric units are km (1 unit = 1 km): metres.
            f(p.correction_p99.map(|u| u * 1e3), 1),
            f(p.effect_p50_ms, 0),
            f(p.effect_p99_ms, 0),
            c.player_bytes_per_s * 8.0 / 1e3,
            f(sp.gap_p99_ms, 0),
            f(sp.held_fraction.map(|h| h * 100.0), 2),
            c.spectator_bytes_per_s * 8.0 / 1e3,
            c.desyncs,
            c.failed_sessions,
            c.measured_loss_down * 100.0,
            c.measured_loss_up * 100.0,
            browser_columns(c.browser.as_ref()),
        );
        if let Some(problem) = c.browser.as_ref().and_then(|b| b.problem.as_deref()) {
            notes.push(format!(
                "browser, {} RTT {:.0} ms loss {:.0} % jitter {:.0} ms: {problem}",
                c.spec.transport.as_str(),
                c.spec.rtt_ms,
                c.spec.loss * 100.0,
                c.spec.jitter_ms
            ));
        }
    }
    for n in notes {
        let _ = writeln!(s, "{n}");
    }
    s
}

/// The browser's four cells: transport used (`!` when not the one asked), held %, gap p99, fps.
fn browser_columns(b: Option<&BrowserCell>) -> String {
    match b {
        None => "off | – | – | –".into(),
        Some(BrowserCell { report: None, .. }) => "FAILED | – | – | –".into(),
        Some(BrowserCell {
            report: Some(r),
            problem,
        }) => format!(
            "{}{} | {} | {} | {:.0}",
            if r.transport.is_empty() {
                "none"
            } else {
                &r.transport
            },
            if problem.is_some() { "!" } else { "" },
            f(r.held_fraction.map(|h| h * 100.0), 2),
            f(r.gaps.p99, 0),
            r.fps
        ),
    }
}

/// The progress line's browser part: `, browser wt held 0.40 % gap p99 61 ms 48 fps`, or its problem.
#[must_use]
pub fn browser_note(b: Option<&BrowserCell>) -> String {
    match b {
        None => String::new(),
        Some(BrowserCell {
            problem: Some(p), ..
        }) => format!(", browser: {p}"),
        Some(BrowserCell {
            report: Some(r), ..
        }) => format!(
            ", browser {} held {} % gap p99 {} ms {:.0} fps",
            r.transport,
            f(r.held_fraction.map(|h| h * 100.0), 2),
            f(r.gaps.p99, 0),
            r.fps
        ),
        Some(BrowserCell { .. }) => ", browser: no report".into(),
    }
}

/// One panel per transport; in it one line per (round trip, jitter), points (loss %, players'
/// gap p99 ms) in loss order.
#[must_use]
pub fn chart_panels(cells: &[CellFigures]) -> Vec<ChartPanel> {
    let mut transports: Vec<_> = cells.iter().map(|c| c.spec.transport).collect();
    transports.dedup();
    let mut rtts: Vec<f64> = cells.iter().map(|c| c.spec.rtt_ms).collect();
    rtts.sort_by(f64::total_cmp);
    rtts.dedup();
    let mut jitters: Vec<f64> = cells.iter().map(|c| c.spec.jitter_ms).collect();
    jitters.sort_by(f64::total_cmp);
    jitters.dedup();
    transports
        .into_iter()
        .map(|t| {
            let mut series = Vec::new();
            for (ri, &rtt) in rtts.iter().enumerate() {
                for (ji, &jit) in jitters.iter().enumerate() {
                    let mut points: Vec<(f64, f64)> = cells
                        .iter()
                        .filter(|c| {
                            c.spec.transport == t && c.spec.rtt_ms == rtt && c.spec.jitter_ms == jit
                        })
                        .filter_map(|c| c.players.gap_p99_ms.map(|g| (c.spec.loss * 100.0, g)))
                        .collect();
                    points.sort_by(|a, b| a.0.total_cmp(&b.0));
                    if !points.is_empty() {
                        series.push(Series {
                            label: format!("RTT {rtt:.0} ms, jitter {jit:.0} ms"),
                            colour: ri,
                            dashed: ji > 0,
                            points,
                        });
                    }
                }
            }
            ChartPanel {
                title: format!(
                    "{}: snapshot gap p99 at the players (ms) against loss (%)",
                    t.as_str()
                ),
                series,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linkbench::{CellSpec, Transport};

    fn cell(rtt: f64, loss: f64, jitter: f64, gap: f64) -> CellFigures {
        CellFigures {
            spec: CellSpec {
                rtt_ms: rtt,
                loss,
                jitter_ms: jitter,
                transport: Transport::Ws,
            },
            players: crate::feel::FeelFigures {
                gap_p99_ms: Some(gap),
                held_fraction: Some(0.0125),
                ..Default::default()
            },
            spectators: crate::feel::FeelFigures::default(),
            player_bytes_per_s: 5000.0,
            spectator_bytes_per_s: 4000.0,
            hashes_checked: 10,
            desyncs: 0,
            failed_sessions: 0,
            apply_errors: 0,
            measured_loss_down: loss,
            measured_loss_up: loss,
            browser: None,
        }
    }

    #[test]
    fn a_row_per_cell_and_a_line_per_rtt_and_jitter() {
        let cells = vec![
            cell(20.0, 0.0, 0.0, 40.0),
            cell(20.0, 0.02, 0.0, 90.0),
            cell(20.0, 0.0, 10.0, 45.0),
            cell(100.0, 0.0, 0.0, 41.0),
        ];
        let t = table(&cells);
        assert_eq!(t.lines().count(), 2 + cells.len());
        assert!(t.contains("| ws | 20 | 2 | 0 | –/90/– | 1.25 |"), "{t}");
        assert!(t.contains("| 40.0 |"), "5000 B/s is 40 kbit/s: {t}");
        assert!(t.contains("| off | – | – | – |"), "no browser: {t}");
        let panels = chart_panels(&cells);
        assert_eq!(panels.len(), 1);
        let lines: Vec<(&str, usize)> = panels[0]
            .series
            .iter()
            .map(|s| (s.label.as_str(), s.points.len()))
            .collect();
        assert_eq!(
            lines,
            vec![
                ("RTT 20 ms, jitter 0 ms", 2),
                ("RTT 20 ms, jitter 10 ms", 1),
                ("RTT 100 ms, jitter 0 ms", 1)
            ]
        );
        assert_eq!(panels[0].series[0].points, vec![(0.0, 40.0), (2.0, 90.0)]);
    }

    #[test]
    fn the_browser_columns_say_what_it_measured_or_why_not() {
        use crate::linkbench::browser::{BrowserGaps, BrowserReport};
        let report = |transport: &str| BrowserReport {
            asked: "wt".into(),
            transport: transport.into(),
            seconds: 8.0,
            join_ms: 2000.0,
            frames: 400,
            held: 2,
            held_fraction: Some(0.005),
            fps: 50.2,
            gaps: BrowserGaps {
                count: 160,
                p50: Some(50.0),
                p99: Some(66.6),
                max: Some(90.0),
            },
            rtt_ms: Some(100.0),
            errors: Vec::new(),
        };
        let mut ok = cell(100.0, 0.02, 0.0, 60.0);
        ok.spec.transport = Transport::Wt;
        ok.browser = Some(BrowserCell {
            report: Some(report("wt")),
            problem: None,
        });
        let mut wrong = ok.clone();
        wrong.browser = Some(BrowserCell {
            report: Some(report("ws")),
            problem: Some("asked for wt, the page used ws".into()),
        });
        let mut failed = ok.clone();
        failed.browser = Some(BrowserCell {
            report: None,
            problem: Some("the browser player failed: launch timeout".into()),
        });
        let t = table(&[ok.clone(), wrong, failed]);
        assert!(t.contains("| wt | 0.50 | 67 | 50 |"), "{t}");
        assert!(t.contains("| ws! | 0.50 | 67 | 50 |"), "{t}");
        assert!(t.contains("| FAILED | – | – | – |"), "{t}");
        assert!(
            t.contains(
                "browser, wt RTT 100 ms loss 2 % jitter 0 ms: asked for wt, the page used ws"
            ),
            "{t}"
        );
        assert!(
            t.contains("the browser player failed: launch timeout"),
            "{t}"
        );
        assert_eq!(
            browser_note(ok.browser.as_ref()),
            ", browser wt held 0.50 % gap p99 67 ms 50 fps"
        );
    }
}
