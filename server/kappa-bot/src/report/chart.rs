//! The report as a picture: [`chart_svg`], a hand-written SVG of three panels over the run's
//! time — tick time (p50, p99, CPU-time p99 and the p99 limit), server RSS (with the end of the
//! warm-up) and CPU (the server, the bots, the rest of the machine) — and its axis helpers
//! ([`Panel`], shared with the link bench's chart in `link_chart`).

use std::fmt::Write as _;

use super::{Report, SamplePoint};

/// Chart geometry.
pub(super) const WIDTH: f64 = 960.0;
pub(super) const PANEL_HEIGHT: f64 = 240.0;
pub(super) const LEFT: f64 = 80.0;
pub(super) const RIGHT: f64 = 30.0;
pub(super) const TOP: f64 = 40.0;
pub(super) const GAP: f64 = 70.0;

/// "Nice" axis maximum: 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 × 10ⁿ at or above `v`.
pub(super) fn nice_max(v: f64) -> f64 {
    if !(v > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(v.log10().floor());
    for m in [1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0] {
        if m * e >= v {
            return m * e;
        }
    }
    10.0 * e
}

/// One panel: the x axis from 0 to `t_max` (labelled in `x_unit`), the y axis from 0 to `y_max`.
pub(super) struct Panel {
    pub(super) top: f64,
    pub(super) t_max: f64,
    pub(super) y_max: f64,
    pub(super) x_unit: &'static str,
}

impl Panel {
    fn x(&self, t: f64) -> f64 {
        LEFT + (WIDTH - LEFT - RIGHT) * (t / self.t_max).clamp(0.0, 1.0)
    }
    fn y(&self, v: f64) -> f64 {
        self.top + PANEL_HEIGHT * (1.0 - (v / self.y_max).clamp(0.0, 1.0))
    }

    pub(super) fn frame(&self, out: &mut String, title: &str, unit: &str) {
        let _ = writeln!(
            out,
            r##"<text x="{LEFT}" y="{:.1}" font-size="15" font-weight="bold">{title}</text>"##,
            self.top - 12.0
        );
        for i in 0..=4 {
            let v = self.y_max * f64::from(i) / 4.0;
            let y = self.y(v);
            let _ = writeln!(
                out,
                r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{} {unit}</text>"##,
                WIDTH - RIGHT,
                LEFT - 6.0,
                y + 4.0,
                trim(v)
            );
        }
        for i in 0..=6 {
            let t = self.t_max * f64::from(i) / 6.0;
            let x = self.x(t);
            let _ = writeln!(
                out,
                r##"<text x="{x:.1}" y="{:.1}" font-size="11" text-anchor="middle">{} {}</text>"##,
                self.top + PANEL_HEIGHT + 16.0,
                trim(t),
                self.x_unit
            );
        }
        let _ = writeln!(
            out,
            r##"<rect x="{LEFT}" y="{:.1}" width="{:.1}" height="{PANEL_HEIGHT}" fill="none" stroke="#444"/>"##,
            self.top,
            WIDTH - LEFT - RIGHT
        );
    }

    pub(super) fn line(&self, out: &mut String, pts: &[(f64, f64)], color: &str, dash: bool) {
        if pts.is_empty() {
            return;
        }
        let mut d = String::new();
        for (i, &(t, v)) in pts.iter().enumerate() {
            let _ = write!(
                d,
                "{}{:.1},{:.1} ",
                if i == 0 { "M" } else { "L" },
                self.x(t),
                self.y(v)
            );
        }
        let _ = writeln!(
            out,
            r##"<path d="{}" fill="none" stroke="{color}" stroke-width="1.6"{}/>"##,
            d.trim_end(),
            if dash {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            }
        );
    }
}

fn trim(v: f64) -> String {
    let s = if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

pub(super) fn legend(out: &mut String, x: f64, y: f64, items: &[(&str, &str, bool)]) {
    let mut x = x;
    for &(label, color, dash) in items {
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="{color}" stroke-width="2"{}/><text x="{:.1}" y="{:.1}" font-size="12">{label}</text>"##,
            x + 22.0,
            if dash {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            },
            x + 27.0,
            y + 4.0
        );
        x += 40.0 + 7.0 * label.len() as f64;
    }
}

/// The SVG chart: tick time (p50, p99 per sample interval, and the p99 limit), server RSS (with
/// the end of the warm-up), and CPU (the server, the bots, the rest of the machine).
#[must_use]
pub fn chart_svg(report: &Report, p99_limit_us: f64) -> String {
    let s = &report.samples;
    // The run's own length (not rounded up: a 600 s run ends at the right edge).
    let t_max = s.last().map_or(1.0, |p| p.t_s).max(1.0);
    let p99: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.tick_p99_us.map(|v| (p.t_s, v)))
        .collect();
    let p50: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.tick_p50_us.map(|v| (p.t_s, v)))
        .collect();
    let tick_max = p99.iter().map(|&(_, v)| v).fold(p99_limit_us, f64::max);
    let rss: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.rss_bytes.map(|b| (p.t_s, b as f64 / 1048576.0)))
        .collect();
    let rss_max = rss.iter().map(|&(_, v)| v).fold(0.0, f64::max);
    let height = TOP + 3.0 * PANEL_HEIGHT + 2.0 * GAP + 60.0;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif">"##
    );
    let _ = writeln!(out, r##"<rect width="100%" height="100%" fill="white"/>"##);
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="20" font-size="13" text-anchor="middle">{}</text>"##,
        WIDTH / 2.0,
        xml_escape(&format!(
            "kappa-soak: {} matches × {} bots + {} spectators, {:.0} s — {}",
            report.run.matches,
            report.run.bots_per_match,
            report.run.spectators,
            report.run.measured_s,
            if report.pass { "PASS" } else { "FAIL" }
        ))
    );
    let ticks = Panel {
        x_unit: "s",
        top: TOP + 20.0,
        t_max,
        y_max: nice_max(tick_max * 1.1),
    };
    ticks.frame(&mut out, "Tick time per sample interval", "µs");
    ticks.line(
        &mut out,
        &[(0.0, p99_limit_us), (t_max, p99_limit_us)],
        "#c00",
        true,
    );
    let cpu99: Vec<(f64, f64)> = s
        .iter()
        .filter_map(|p| p.tick_cpu_p99_us.map(|v| (p.t_s, v)))
        .collect();
    ticks.line(&mut out, &p50, "#1f77b4", false);
    ticks.line(&mut out, &p99, "#ff7f0e", false);
    ticks.line(&mut out, &cpu99, "#2ca02c", false);
    legend(
        &mut out,
        LEFT + 300.0,
        ticks.top - 16.0,
        &[
            ("p50", "#1f77b4", false),
            ("p99", "#ff7f0e", false),
            ("CPU-time p99", "#2ca02c", false),
            ("p99 limit", "#c00", true),
        ],
    );
    let mem = Panel {
        x_unit: "s",
        top: ticks.top + PANEL_HEIGHT + GAP,
        t_max,
        y_max: nice_max(rss_max * 1.15),
    };
    mem.frame(&mut out, "Server RSS", "MiB");
    if report.run.warmup_s > 0.0 {
        let x = mem.x(report.run.warmup_s);
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#888" stroke-dasharray="3 3"/><text x="{:.1}" y="{:.1}" font-size="11">warm-up</text>"##,
            mem.top,
            mem.top + PANEL_HEIGHT,
            x + 4.0,
            mem.top + 14.0
        );
    }
    mem.line(&mut out, &rss, "#2ca02c", false);
    let cpu = Panel {
        x_unit: "s",
        top: mem.top + PANEL_HEIGHT + GAP,
        t_max,
        y_max: report.cpu.cores.max(1) as f64,
    };
    cpu.frame(&mut out, "CPU", "cores");
    let series = |f: fn(&SamplePoint) -> Option<f64>| -> Vec<(f64, f64)> {
        s.iter().filter_map(|p| f(p).map(|v| (p.t_s, v))).collect()
    };
    cpu.line(&mut out, &series(|p| p.other_cores), "#999", false);
    cpu.line(&mut out, &series(|p| p.soak_cores), "#9467bd", false);
    cpu.line(&mut out, &series(|p| p.server_cores), "#d62728", false);
    cpu.line(&mut out, &series(|p| p.server_wait_cores), "#d62728", true);
    legend(
        &mut out,
        LEFT + 300.0,
        cpu.top - 16.0,
        &[
            ("server", "#d62728", false),
            ("server waiting for a CPU", "#d62728", true),
            ("bots", "#9467bd", false),
            ("rest of the machine", "#999", false),
        ],
    );
    if rss.is_empty() {
        let _ = writeln!(
            out,
            r##"<text x="{:.1}" y="{:.1}" font-size="13" text-anchor="middle">RSS not sampled (external server)</text>"##,
            WIDTH / 2.0,
            mem.top + PANEL_HEIGHT / 2.0
        );
    }
    out.push_str("</svg>\n");
    out
}

pub(super) fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_is_well_formed_svg() {
        let mut r = Report::default();
        r.run.warmup_s = 5.0;
        for i in 0..30 {
            let t = f64::from(i);
            r.samples.push(SamplePoint {
                t_s: t,
                rss_bytes: Some(20_000_000 + 1000 * i as u64),
                tick_p50_us: Some(80.0 + t),
                tick_p99_us: Some(300.0 + 2.0 * t),
                ticks: 60.0,
                ..SamplePoint::default()
            });
        }
        let svg = chart_svg(&r, 2000.0);
        assert!(svg.starts_with("<svg"));
        assert!(svg.trim_end().ends_with("</svg>"));
        assert_eq!(
            svg.matches("<path").count(),
            4,
            "limit, p50, p99, rss (no CPU samples)"
        );
        assert!(!svg.contains("NaN"));
    }

    #[test]
    fn nice_axes() {
        assert_eq!(nice_max(0.0), 1.0);
        assert_eq!(nice_max(1.3), 1.5);
        assert_eq!(nice_max(2200.0), 2500.0);
        assert_eq!(nice_max(600.0), 600.0);
        assert_eq!(nice_max(61.0), 80.0);
        assert_eq!(trim(2.50), "2.5");
        assert_eq!(trim(120.0), "120");
    }
}
