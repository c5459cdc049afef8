//! Just enough of the Prometheus text exposition (and OpenMetrics, which `/metrics` serves) to
//! read the server's metrics: samples by name and labels, counters summed over labels,
//! cumulative histogram buckets, and quantiles estimated from them.

/// One sample line: `name{labels} value`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Metric name with its suffix (`_total`, `_bucket`, …).
    pub name: String,
    /// The raw label set between the braces (empty without labels).
    pub labels: String,
    /// The value.
    pub value: f64,
}

/// A parsed scrape.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scrape {
    /// Every sample, in order.
    pub samples: Vec<Sample>,
}

/// A histogram's cumulative buckets: `(upper bound, observations ≤ bound)`, bounds ascending,
/// the last `+Inf`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Buckets {
    /// `(le, cumulative count)`.
    pub buckets: Vec<(f64, f64)>,
    /// `_sum`.
    pub sum: f64,
    /// `_count`.
    pub count: f64,
}

impl Scrape {
    /// Parse the text; comment lines and lines that do not parse are skipped.
    #[must_use]
    pub fn parse(text: &str) -> Self {
        let mut samples = Vec::new();
        for line in text.lines() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let (head, value) = match line.rfind('}') {
                Some(close) => (&line[..=close], line[close + 1..].trim()),
                None => match line.split_once(' ') {
                    Some((h, v)) => (h, v.trim()),
                    None => continue,
                },
            };
            // A timestamp may follow the value.
            let value = value.split_whitespace().next().unwrap_or("");
            let Some(value) = parse_value(value) else {
                continue;
            };
            let (name, labels) = match head.split_once('{') {
                Some((n, rest)) => (n, rest.trim_end_matches('}')),
                None => (head, ""),
            };
            samples.push(Sample {
                name: name.to_owned(),
                labels: labels.to_owned(),
                value,
            });
        }
        Self { samples }
    }

    /// The sum of every sample called `name` (over all label sets); 0 when absent.
    #[must_use]
    pub fn sum(&self, name: &str) -> f64 {
        self.samples
            .iter()
            .filter(|s| s.name == name)
            .map(|s| s.value)
            .sum()
    }

    /// Whether any sample is called `name`.
    #[must_use]
    pub fn has(&self, name: &str) -> bool {
        self.samples.iter().any(|s| s.name == name)
    }

    /// The value of `name` with exactly the label set `labels` (e.g. `error="FLOOD"`).
    #[must_use]
    pub fn get(&self, name: &str, labels: &str) -> Option<f64> {
        self.samples
            .iter()
            .find(|s| s.name == name && s.labels == labels)
            .map(|s| s.value)
    }

    /// The histogram `name` (its `_bucket`, `_sum`, `_count` samples).
    #[must_use]
    pub fn histogram(&self, name: &str) -> Buckets {
        let bucket = format!("{name}_bucket");
        let mut buckets: Vec<(f64, f64)> = self
            .samples
            .iter()
            .filter(|s| s.name == bucket)
            .filter_map(|s| {
                label(&s.labels, "le")
                    .and_then(parse_value)
                    .map(|le| (le, s.value))
            })
            .collect();
        buckets.sort_by(|a, b| a.0.total_cmp(&b.0));
        Buckets {
            buckets,
            sum: self.sum(&format!("{name}_sum")),
            count: self.sum(&format!("{name}_count")),
        }
    }
}

fn parse_value(v: &str) -> Option<f64> {
    match v {
        "+Inf" | "Inf" => Some(f64::INFINITY),
        "-Inf" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        _ => v.parse().ok(),
    }
}

/// The value of label `key` in a raw label set.
fn label<'a>(labels: &'a str, key: &str) -> Option<&'a str> {
    labels.split(',').find_map(|kv| {
        let (k, v) = kv.split_once('=')?;
        (k.trim() == key).then(|| v.trim().trim_matches('"'))
    })
}

impl Buckets {
    /// The observations between an earlier scrape `before` and this one (same bounds).
    #[must_use]
    pub fn since(&self, before: &Self) -> Self {
        let buckets = self
            .buckets
            .iter()
            .map(|&(le, c)| {
                let b = before
                    .buckets
                    .iter()
                    .find(|(l, _)| *l == le)
                    .map_or(0.0, |&(_, c)| c);
                (le, (c - b).max(0.0))
            })
            .collect();
        Self {
            buckets,
            sum: self.sum - before.sum,
            count: (self.count - before.count).max(0.0),
        }
    }

    /// The `q`-quantile (0..=1), interpolated linearly inside its bucket as Prometheus'
    /// `histogram_quantile` does; a quantile in the `+Inf` bucket is the largest finite bound.
    /// `None` without observations.
    #[must_use]
    pub fn quantile(&self, q: f64) -> Option<f64> {
        let total = self.buckets.last().map(|&(_, c)| c)?;
        if !(total > 0.0) {
            return None;
        }
        let rank = q.clamp(0.0, 1.0) * total;
        let mut lower = 0.0;
        let mut below = 0.0;
        for &(le, c) in &self.buckets {
            if c >= rank {
                if le.is_infinite() {
                    return Some(lower);
                }
                let inside = c - below;
                let frac = if inside > 0.0 {
                    (rank - below) / inside
                } else {
                    1.0
                };
                return Some(lower + (le - lower) * frac);
            }
            lower = le;
            below = c;
        }
        Some(lower)
    }

    /// The fraction of observations at or below `bound` (which should be a bucket bound).
    #[must_use]
    pub fn fraction_at_most(&self, bound: f64) -> Option<f64> {
        let total = self.buckets.last().map(|&(_, c)| c)?;
        if !(total > 0.0) {
            return None;
        }
        let c = self
            .buckets
            .iter()
            .rev()
            .find(|(le, _)| *le <= bound)
            .map_or(0.0, |&(_, c)| c);
        Some(c / total)
    }

    /// The smallest bucket bound that holds every observation: an upper bound of the maximum
    /// (`None` without observations; infinite when some fell in `+Inf`).
    #[must_use]
    pub fn max_bound(&self) -> Option<f64> {
        let total = self.buckets.last().map(|&(_, c)| c)?;
        if !(total > 0.0) {
            return None;
        }
        self.buckets
            .iter()
            .find(|(_, c)| *c >= total)
            .map(|&(le, _)| le)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"# HELP kappa_tick_seconds Wall time of one simulation tick.
# TYPE kappa_tick_seconds histogram
kappa_tick_seconds_sum 0.5
kappa_tick_seconds_count 100
kappa_tick_seconds_bucket{le="0.0001"} 50
kappa_tick_seconds_bucket{le="0.001"} 99
kappa_tick_seconds_bucket{le="0.002"} 100
kappa_tick_seconds_bucket{le="+Inf"} 100
# TYPE kappa_protocol_errors counter
kappa_protocol_errors_total{error="FLOOD"} 2
kappa_protocol_errors_total{error="BAD_MESSAGE"} 3
kappa_connections{role="player"} 8
# EOF
"#;

    #[test]
    fn parses_counters_and_histograms() {
        let s = Scrape::parse(TEXT);
        assert_eq!(s.sum("kappa_protocol_errors_total"), 5.0);
        assert_eq!(
            s.get("kappa_protocol_errors_total", r#"error="FLOOD""#),
            Some(2.0)
        );
        assert_eq!(s.get("kappa_connections", r#"role="player""#), Some(8.0));
        let h = s.histogram("kappa_tick_seconds");
        assert_eq!(h.count, 100.0);
        assert_eq!(h.buckets.len(), 4);
        assert_eq!(h.buckets[3].0, f64::INFINITY);
        // The median is the 50th observation: the top of the first bucket.
        assert!((h.quantile(0.5).unwrap() - 1e-4).abs() < 1e-12);
        // p99: rank 99, the top of the second bucket.
        assert!((h.quantile(0.99).unwrap() - 1e-3).abs() < 1e-12);
        // p75: halfway into the second bucket, linearly.
        let p75 = h.quantile(0.745).unwrap();
        assert!(
            (p75 - (1e-4 + 0.9e-3 * (24.5 / 49.0))).abs() < 1e-9,
            "{p75}"
        );
        assert_eq!(h.fraction_at_most(0.002), Some(1.0));
        assert_eq!(h.fraction_at_most(0.001), Some(0.99));
        assert_eq!(h.max_bound(), Some(0.002));
    }

    #[test]
    fn differences_between_scrapes() {
        let a = Scrape::parse(TEXT).histogram("kappa_tick_seconds");
        let more = TEXT
            .replace("} 50", "} 60")
            .replace("} 99", "} 110")
            .replace(r#"0.002"} 100"#, r#"0.002"} 111"#)
            .replace(r#"+Inf"} 100"#, r#"+Inf"} 112"#);
        let b = Scrape::parse(&more).histogram("kappa_tick_seconds");
        let d = b.since(&a);
        assert_eq!(d.buckets.last().unwrap().1, 12.0);
        assert_eq!(d.max_bound(), Some(f64::INFINITY));
        assert_eq!(
            d.quantile(1.0),
            Some(0.002),
            "+Inf answers the largest finite bound"
        );
        assert!(Buckets::default().quantile(0.5).is_none());
    }
}
