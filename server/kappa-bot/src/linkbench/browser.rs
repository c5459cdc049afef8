//! The cell's headless Chromium player: [`spawn`] starts the Node script
//! `tests/e2e/link-player.mts` inside side B (`ip netns exec`), so the browser's every byte
//! crosses the emulated link like the bots'; it joins the match as a player with
//! `?transport=ws|wt`, flies scripted keys for the play time and prints one JSON line of what
//! the page's debug hook measured ([`BrowserReport`]). [`BrowserPlayer::finish`] turns that line
//! (or its absence) into a [`BrowserCell`]: the figures, and a problem when Chromium failed or
//! used another transport than asked — a cell never has a silent gap.
//!
//! Chromium renders on SwiftShader (CPU), which costs about a core: with the browser on, the
//! server and the bots run under that load.

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use tokio::io::AsyncReadExt;
use tokio::process::{Child, Command};

use super::args::Transport;

/// The browser's snapshot gaps over its play window, ms.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BrowserGaps {
    /// Gaps in the window.
    pub count: u64,
    /// p50, ms.
    pub p50: Option<f64>,
    /// p99, ms.
    pub p99: Option<f64>,
    /// The longest, ms.
    pub max: Option<f64>,
}

/// The script's line (`BrowserReport` of link-player.mts), over its play window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct BrowserReport {
    /// The transport asked for (`?transport=`).
    pub asked: String,
    /// The transport the page used (its debug hook).
    pub transport: String,
    /// The play window, s.
    pub seconds: f64,
    /// Page load to live with a slot, ms.
    pub join_ms: f64,
    /// Frames drawn in the window.
    pub frames: u64,
    /// Frames whose remote entities had no snapshot to interpolate to.
    pub held: u64,
    /// `held / frames`.
    pub held_fraction: Option<f64>,
    /// Frames per second drawn.
    pub fps: f64,
    /// Snapshot inter-arrival gaps at the page.
    pub gaps: BrowserGaps,
    /// The page's smoothed RTT at the end, ms.
    pub rtt_ms: Option<f64>,
    /// Console and page errors.
    pub errors: Vec<String>,
}

/// One cell's browser outcome.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BrowserCell {
    /// What the page measured (absent when it failed before measuring).
    pub report: Option<BrowserReport>,
    /// Why the figures are missing or not what was asked (Chromium failed, another transport).
    pub problem: Option<String>,
}

#[derive(Deserialize)]
struct Failure {
    ok: bool,
    #[serde(default)]
    error: String,
}

/// Read the script's output: its last JSON line, checked against the transport asked.
#[must_use]
pub fn parse_outcome(
    stdout: &str,
    stderr: &str,
    status: Option<i32>,
    asked: Transport,
) -> BrowserCell {
    let line = stdout
        .lines()
        .rev()
        .find(|l| l.trim_start().starts_with('{'));
    let Some(line) = line else {
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        let tail = lines[lines.len().saturating_sub(3)..].join(" / ");
        return BrowserCell {
            report: None,
            problem: Some(format!(
                "the browser player printed no result (exit {}): {tail}",
                status.map_or_else(|| "killed".into(), |c| c.to_string())
            )),
        };
    };
    if let Ok(f) = serde_json::from_str::<Failure>(line)
        && !f.ok
    {
        return BrowserCell {
            report: None,
            problem: Some(format!("the browser player failed: {}", f.error)),
        };
    }
    match serde_json::from_str::<BrowserReport>(line) {
        Err(e) => BrowserCell {
            report: None,
            problem: Some(format!(
                "the browser player's line did not parse ({e}): {line}"
            )),
        },
        Ok(r) => {
            let problem = (r.transport != asked.as_str()).then(|| {
                format!(
                    "asked for {}, the page used {}",
                    asked.as_str(),
                    if r.transport.is_empty() {
                        "none"
                    } else {
                        &r.transport
                    }
                )
            });
            BrowserCell {
                report: Some(r),
                problem,
            }
        }
    }
}

/// What [`spawn`] needs.
#[derive(Clone, Debug)]
pub struct BrowserSpec {
    /// The clients' namespace (side B).
    pub netns: String,
    /// The page's server, `http://HOST:PORT`.
    pub base: String,
    /// The match to join.
    pub match_id: String,
    /// The transport to ask for.
    pub transport: Transport,
    /// Play time (the window measured).
    pub play: Duration,
    /// `tests/e2e/link-player.mts`.
    pub script: PathBuf,
    /// Where `node --import tsx` resolves from (the repository root).
    pub root: PathBuf,
}

/// The running browser player.
pub struct BrowserPlayer {
    child: Child,
    asked: Transport,
    deadline: Duration,
}

/// How long past the play time the player may take (Chromium's start, the join over the link).
pub const BROWSER_SLACK: Duration = Duration::from_secs(90);

/// Start the browser player inside `spec.netns`.
///
/// # Errors
/// `ip netns exec node …` could not be started.
pub fn spawn(spec: &BrowserSpec) -> std::io::Result<BrowserPlayer> {
    let mut c = Command::new("ip");
    c.args(["netns", "exec", &spec.netns, "node", "--import", "tsx"])
        .arg(&spec.script)
        .args(["--base", &spec.base, "--match", &spec.match_id])
        .args(["--transport", spec.transport.as_str()])
        .arg("--seconds")
        .arg(format!("{:.1}", spec.play.as_secs_f64()))
        .args(["--name", "chromium"])
        .current_dir(&spec.root)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .kill_on_drop(true);
    Ok(BrowserPlayer {
        child: c.spawn()?,
        asked: spec.transport,
        deadline: spec.play + BROWSER_SLACK,
    })
}

impl BrowserPlayer {
    /// Wait for the script's line (at most the play time and [`BROWSER_SLACK`]; then it is killed).
    pub async fn finish(mut self) -> BrowserCell {
        let mut out = self.child.stdout.take();
        let mut err = self.child.stderr.take();
        let read = async {
            let (mut o, mut e) = (String::new(), String::new());
            let ro = async {
                if let Some(s) = out.as_mut() {
                    let _ = s.read_to_string(&mut o).await;
                }
            };
            let re = async {
                if let Some(s) = err.as_mut() {
                    let _ = s.read_to_string(&mut e).await;
                }
            };
            tokio::join!(ro, re);
            let status = self.child.wait().await.ok().and_then(|s| s.code());
            (o, e, status)
        };
        match tokio::time::timeout(self.deadline, read).await {
            Ok((o, e, status)) => parse_outcome(&o, &e, status, self.asked),
            Err(_) => {
                let _ = self.child.kill().await;
                BrowserCell {
                    report: None,
                    problem: Some(format!(
                        "the browser player did not finish within {:.0} s",
                        self.deadline.as_secs_f64()
                    )),
                }
            }
        }
    }
}

/// Check the browser player can run here: the script, the built client, `node`.
///
/// # Errors
/// A missing piece, with what to do about it.
pub fn check(script: &Path, static_dir: &Path) -> anyhow::Result<()> {
    anyhow::ensure!(
        script.is_file(),
        "no browser player at {} (run from the repository root, or --browser off)",
        script.display()
    );
    anyhow::ensure!(
        static_dir.join("index.html").is_file(),
        "no built client in {}: npm run build -w client (or --browser off)",
        static_dir.display()
    );
    let node = std::process::Command::new("node").arg("--version").output();
    anyhow::ensure!(
        node.is_ok_and(|o| o.status.success()),
        "no `node` on PATH for the browser player (or --browser off)"
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE: &str = r#"{"ok":true,"asked":"wt","transport":"wt","seconds":8.01,"joinMs":2100,"frames":420,"held":3,"heldFraction":0.00714,"fps":52.4,"gaps":{"count":160,"p50":50,"p99":68.5,"max":120},"rttMs":101.5,"errors":[]}"#;

    #[test]
    fn a_report_line_is_read_and_checked_against_the_transport_asked() {
        let c = parse_outcome(&format!("noise\n{LINE}\n"), "", Some(0), Transport::Wt);
        assert_eq!(c.problem, None);
        let r = c.report.expect("a report");
        assert_eq!((r.frames, r.held), (420, 3));
        assert_eq!(r.gaps.p99, Some(68.5));
        assert_eq!(r.rtt_ms, Some(101.5));
        let other = parse_outcome(LINE, "", Some(0), Transport::Ws);
        assert_eq!(
            other.problem.as_deref(),
            Some("asked for ws, the page used wt")
        );
        assert!(other.report.is_some(), "the figures are kept, and flagged");
    }

    #[test]
    fn failures_are_said_never_silent() {
        let f = parse_outcome(
            r#"{"ok":false,"error":"browserType.launch: Timeout 60000ms exceeded"}"#,
            "",
            Some(1),
            Transport::Ws,
        );
        assert!(f.report.is_none());
        assert!(f.problem.unwrap().contains("launch: Timeout"));
        let none = parse_outcome(
            "",
            "Error: Cannot find module 'tsx'\n",
            Some(1),
            Transport::Ws,
        );
        assert!(
            none.problem
                .unwrap()
                .contains("(exit 1): Error: Cannot find module 'tsx'")
        );
        let bad = parse_outcome("{\"ok\":true}", "", Some(0), Transport::Ws);
        assert!(bad.problem.unwrap().contains("did not parse"));
    }
}
