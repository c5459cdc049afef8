//! The link bench's picture: [`link_chart_svg`], one panel per transport of a figure (the
//! snapshot gap p99) against the link's loss, one line per round trip and jitter (colour: the
//! round trip; dashed: with jitter). Drawn with the soak chart's [`Panel`] helpers.

use std::fmt::Write as _;

use super::chart::{GAP, LEFT, PANEL_HEIGHT, Panel, TOP, WIDTH, legend, nice_max, xml_escape};

/// One line of a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Its legend, e.g. `100 ms`.
    pub label: String,
    /// Colour index (the same index, the same colour in every panel).
    pub colour: usize,
    /// Drawn dashed.
    pub dashed: bool,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
}

/// One panel: its title and lines.
#[derive(Clone, Debug)]
pub struct ChartPanel {
    /// E.g. `ws: snapshot gap p99 at the client`.
    pub title: String,
    /// Its lines.
    pub series: Vec<Series>,
}

const COLOURS: [&str; 6] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
];

/// The SVG: `title` on top, then each panel (x in `x_unit`, y in `y_unit`) with its legend.
#[must_use]
pub fn link_chart_svg(
    title: &str,
    panels: &[ChartPanel],
    x_unit: &'static str,
    y_unit: &str,
) -> String {
    let all = || {
        panels
            .iter()
            .flat_map(|p| p.series.iter())
            .flat_map(|s| s.points.iter())
    };
    let x_max = all().map(|&(x, _)| x).fold(0.0, f64::max);
    let y_max = nice_max(all().map(|&(_, y)| y).fold(0.0, f64::max) * 1.1);
    let n = panels.len().max(1) as f64;
    let height = TOP + n * PANEL_HEIGHT + n * GAP + 20.0;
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
        xml_escape(title)
    );
    for (i, p) in panels.iter().enumerate() {
        let panel = Panel {
            top: TOP + 20.0 + i as f64 * (PANEL_HEIGHT + GAP),
            t_max: if x_max > 0.0 { x_max } else { 1.0 },
            y_max,
            x_unit,
        };
        panel.frame(&mut out, &xml_escape(&p.title), y_unit);
        let mut items = Vec::new();
        for s in &p.series {
            let colour = COLOURS[s.colour % COLOURS.len()];
            panel.line(&mut out, &s.points, colour, s.dashed);
            items.push((xml_escape(&s.label), colour, s.dashed));
        }
        let items: Vec<(&str, &str, bool)> =
            items.iter().map(|(l, c, d)| (l.as_str(), *c, *d)).collect();
        legend(&mut out, LEFT, panel.top + PANEL_HEIGHT + 36.0, &items);
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_path_per_series_and_escaped_text() {
        let series = |c| Series {
            label: format!("{c} <ms>"),
            colour: c,
            dashed: c % 2 == 1,
            points: vec![(0.0, 10.0), (2.0, 40.0), (5.0, 90.0)],
        };
        let panels = vec![ChartPanel {
            title: "ws & co".into(),
            series: vec![series(0), series(1)],
        }];
        let svg = link_chart_svg("gap p99", &panels, "%", "ms");
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
        assert_eq!(svg.matches("<path ").count(), 2);
        assert!(svg.contains("ws &amp; co") && svg.contains("1 &lt;ms&gt;"));
        assert!(svg.contains("stroke-dasharray"));
    }
}
