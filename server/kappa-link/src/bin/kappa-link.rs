//! Run with: `kappa-link --rtt 100ms --jitter 10ms --loss 0.02` (as root), then run programs
//! on either side with `ip netns exec NAME …` (the names are printed; side A is 10.77.0.1,
//! side B 10.77.0.2). Ctrl-C, SIGTERM or `--max-time` ends it and removes the namespaces.

use std::time::Duration;

use clap::Parser;
use kappa_link::{ADDR_A, ADDR_B, Link, LinkConfig, Shape};

/// A link between two new network namespaces with delay, jitter and loss.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Round-trip delay (half each way), e.g. 100ms.
    #[arg(long, value_parser = parse_duration, default_value = "0ms")]
    rtt: Duration,
    /// Jitter of each one-way delay (uniform ±), e.g. 10ms.
    #[arg(long, value_parser = parse_duration, default_value = "0ms")]
    jitter: Duration,
    /// Loss probability per packet and direction, 0..1.
    #[arg(long, default_value_t = 0.0)]
    loss: f64,
    /// Rate limit per direction, bits per second (none by default).
    #[arg(long)]
    rate_bps: Option<u64>,
    /// Seed of the loss and jitter draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Stop and clean up after this long.
    #[arg(long, value_parser = parse_duration, default_value = "10m")]
    max_time: Duration,
    /// Use these two existing namespaces (`A,B`) instead of creating two.
    #[arg(long, value_delimiter = ',', num_args = 2)]
    namespaces: Option<Vec<String>>,
}

/// `250ms`, `2s`, `10m`.
fn parse_duration(s: &str) -> Result<Duration, String> {
    let (num, unit) = s
        .find(|c: char| !c.is_ascii_digit() && c != '.')
        .map_or((s, "s"), |i| s.split_at(i));
    let v: f64 = num.parse().map_err(|_| format!("bad duration {s:?}"))?;
    let secs = match unit {
        "ms" => v / 1e3,
        "s" => v,
        "m" => v * 60.0,
        _ => return Err(format!("bad unit in {s:?} (ms, s, m)")),
    };
    Duration::try_from_secs_f64(secs).map_err(|e| format!("{s:?}: {e}"))
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    if !(0.0..=1.0).contains(&args.loss) {
        eprintln!("kappa-link: --loss must be in 0..1");
        return std::process::ExitCode::from(2);
    }
    let shape = Shape {
        rate_bps: args.rate_bps,
        ..Shape::with(args.rtt / 2, args.jitter, args.loss)
    };
    let mut config = LinkConfig::symmetric(shape, args.seed);
    config.max_run = args.max_time;
    config.namespaces = args.namespaces.map(|v| (v[0].clone(), v[1].clone()));
    let link = match Link::start(&config) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("kappa-link: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    println!("A {} {ADDR_A}", link.a().name());
    println!("B {} {ADDR_B}", link.b().name());
    let rt = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("kappa-link: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    rt.block_on(async {
        let term = async {
            match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
                Ok(mut s) => {
                    s.recv().await;
                }
                Err(_) => std::future::pending().await,
            }
        };
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            () = term => {}
            () = tokio::time::sleep(args.max_time) => {}
        }
    });
    let s = link.stats();
    println!(
        "A→B {} in, {} lost, {} delivered; B→A {} in, {} lost, {} delivered",
        s.a_to_b.arrived,
        s.a_to_b.lost,
        s.a_to_b.delivered,
        s.b_to_a.arrived,
        s.b_to_a.lost,
        s.b_to_a.delivered
    );
    drop(link);
    std::process::ExitCode::SUCCESS
}
