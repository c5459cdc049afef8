//! `kappa-sim`: run a bot match (optionally recording it) or re-run a replay; both print a
//! summary (the field, the rounds ended so far, each player's round stats and recorded name:
//! `bot N` for a run's bots, none for a version 3 file) and
//! `hash <hex>` (the final [`World::state_hash`]) as their last line. `replay` checks every
//! state hash the file recorded and fails at the first tick that differs; it re-runs an
//! interrupted file (a crash's) up to its last complete frame and says so on stderr.
//!
//! Run with (from the repository root)
//! ```text
//! cargo run --release -p kappa-sim -- run --surface genus2 --seed 7 --ticks 3600 --bots 4 --record /tmp/m.ksr
//! cargo run --release -p kappa-sim -- replay /tmp/m.ksr
//! ```
//! Exit status: 0 on success, 1 for an unreadable, invalid or diverging replay or a failed write, 2 for
//! bad arguments (from clap).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use kappa_geom::SurfaceKind;
use kappa_sim::bot::Bot;
use kappa_sim::config::{DEFAULT_ROUND_TICKS, DEFAULT_SCORE_LIMIT, MAX_LIVES};
use kappa_sim::replay::{MAX_REPLAY_TICKS, Recorder, Replay};
use kappa_sim::{MatchConfig, PlayerId, RoundPhase, World};

#[derive(Parser, Debug)]
#[command(
    name = "kappa-sim",
    version,
    about = "Deterministic κ-generic Asteroids simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a match of built-in bots and print its final state hash.
    Run {
        /// The surface: torus, elliptic or genus2.
        #[arg(long)]
        surface: SurfaceKind,
        /// PRNG seed.
        #[arg(long)]
        seed: u64,
        /// Ticks to simulate (60 per second).
        #[arg(long, value_parser = clap::value_parser!(u64).range(0..=MAX_REPLAY_TICKS))]
        ticks: u64,
        /// Number of bot players (0–16).
        #[arg(long, value_parser = clap::value_parser!(u8).range(0..=16))]
        bots: u8,
        /// Bullets hit other players' ships; ships that touch destroy each other.
        #[arg(long)]
        pvp: bool,
        /// A ship's own bullets can hit it.
        #[arg(long)]
        friendly_fire: bool,
        /// Lives per player.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(1..=MAX_LIVES as i64))]
        lives: u8,
        /// PvP round time limit, ticks (0 = none).
        #[arg(long, default_value_t = DEFAULT_ROUND_TICKS)]
        round_ticks: u32,
        /// PvP round score limit, points (0 = none).
        #[arg(long, default_value_t = DEFAULT_SCORE_LIMIT)]
        score_limit: u32,
        /// Write a replay of the match to this file.
        #[arg(long)]
        record: Option<PathBuf>,
    },
    /// Re-run a replay file, check its recorded state hashes, and print its final state hash.
    Replay {
        /// The replay file.
        file: PathBuf,
    },
}

fn summary(world: &World, replay: &Replay) {
    let (ships, rocks, bullets) = world.counts();
    println!(
        "surface {} tick {} wave {} ships {ships} rocks {rocks} bullets {bullets}",
        world.config().surface,
        world.tick(),
        world.wave()
    );
    let round = world.round();
    let ended = round.number - u32::from(round.phase == RoundPhase::Playing);
    let phase = match round.phase {
        RoundPhase::Playing => "playing",
        RoundPhase::Results => "results",
    };
    println!(
        "rounds ended {ended} round {} {phase} timer {}",
        round.number, round.timer
    );
    for p in world.players() {
        let s = p.stats;
        // Debug quoting: a name is printed escaped, on its line.
        let name = replay
            .name_at(p.id, world.tick())
            .map_or_else(String::new, |n| format!(" name {n:?}"));
        println!(
            "{} score {} lives {} kills {} deaths {} shots {} hits {} rocks {}/{}/{} alive {} crossings {} mirrored {}{name}",
            p.id,
            p.score,
            p.lives,
            s.kills,
            s.deaths,
            s.shots,
            s.hits,
            s.rocks[0],
            s.rocks[1],
            s.rocks[2],
            s.ticks_alive,
            s.crossings,
            s.mirrored_crossings
        );
    }
    println!("hash {:016x}", world.state_hash());
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            surface,
            seed,
            ticks,
            bots,
            pvp,
            friendly_fire,
            lives,
            round_ticks,
            score_limit,
            record,
        } => {
            let config = MatchConfig {
                pvp,
                friendly_fire,
                lives,
                round_ticks,
                score_limit,
                ..MatchConfig::new(surface)
            };
            let mut world = match World::try_new(config, seed) {
                Ok(w) => w,
                Err(e) => {
                    eprintln!("kappa-sim: {e}");
                    return ExitCode::from(2);
                }
            };
            // A new world is fresh, so recording can start.
            let mut rec = Recorder::start(&world).expect("a new world is fresh");
            let mut players = Vec::new();
            for i in 0..bots {
                let id = PlayerId::new(i).expect("clap limits --bots to MAX_PLAYERS");
                // Slots 0..bots of a fresh world are free.
                rec.join_named(&mut world, id, &format!("bot {}", i + 1))
                    .expect("slot is free in a fresh world");
                players.push(Bot::new(id));
            }
            let mut inputs = Vec::with_capacity(players.len());
            for _ in 0..ticks {
                inputs.clear();
                for bot in &mut players {
                    inputs.push(bot.input(&world));
                }
                rec.step(&mut world, &inputs);
            }
            let replay = rec.finish(&world);
            if let Some(path) = record
                && let Err(e) = std::fs::write(&path, replay.to_bytes())
            {
                eprintln!("kappa-sim: cannot write {}: {e}", path.display());
                return ExitCode::FAILURE;
            }
            summary(&world, &replay);
            ExitCode::SUCCESS
        }
        Command::Replay { file } => {
            let bytes = match std::fs::read(&file) {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("kappa-sim: cannot read {}: {e}", file.display());
                    return ExitCode::FAILURE;
                }
            };
            let replay = match Replay::from_bytes(&bytes) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("kappa-sim: {}: {e}", file.display());
                    return ExitCode::FAILURE;
                }
            };
            match replay.play() {
                Ok(world) => {
                    // On stderr, so that stdout is the run's own summary, line for line.
                    eprintln!(
                        "kappa-sim: {}: {} replay, {} ticks, {} state hashes verified",
                        file.display(),
                        if replay.complete {
                            "complete"
                        } else {
                            "interrupted"
                        },
                        replay.ticks,
                        replay.hashes.len()
                    );
                    summary(&world, &replay);
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("kappa-sim: {}: {e}", file.display());
                    ExitCode::FAILURE
                }
            }
        }
    }
}
