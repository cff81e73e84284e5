//! How the cost per robot-tick grows from 100 to 10,000 robots, measured so that a noisy,
//! shared machine affects every team size alike: the three team sizes take turns, round after
//! round (each round 100,000 robot-ticks per size), every size over the same stretch of
//! simulated time (a fresh team after 5 s of settling, replaced once it reaches 35 s), and the
//! growth is reported per round as well as overall. The criterion bench `team_scale` gives
//! the per-size figures; this gives their ratio without the drift between its runs.
//!
//! ```text
//! cargo run --release -p mindart-runtime --example team_scale_growth -- [ROUNDS]
//! ```

use mindart_lang::ir::Module;
use mindart_lang::pipeline::compile_path;
use mindart_runtime::sim::{Layout, Scenario};
use mindart_runtime::team::{Team, TeamConfig};
use mindart_runtime::trace::NoTrace;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The allocator `mindartc` runs with (src/main.rs), so the figures are the CLI's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

const SIZES: [usize; 3] = [100, 1_000, 10_000];
const WARM_TICKS: u32 = 50;
const LAST_TICK: u32 = 350;
const ROBOT_TICKS_PER_ROUND: usize = 100_000;

fn team(m: &Module, n: usize, seed: u64) -> Result<Team<'_>, String> {
    let mut sc = Scenario::default_scenario().scaled_for(n, 4);
    sc.set("robots.start", "scattered")
        .map_err(|e| e.to_string())?;
    sc.targets.count = (n * 9 / 4).max(9);
    let cfg = TeamConfig {
        robots: n,
        layout: Layout::Uniform,
        seed,
        until_ms: u32::MAX,
        dt_ms: Some(100),
        record_paths: false,
    };
    let mut t = Team::new(m, &sc, &cfg).map_err(|e| e.to_string())?;
    for _ in 0..WARM_TICKS {
        t.tick(&mut NoTrace);
    }
    Ok(t)
}

fn run() -> Result<(), String> {
    let rounds: usize = match std::env::args().nth(1) {
        None => 30,
        Some(a) => a
            .parse()
            .map_err(|_| format!("ROUNDS must be a positive integer, not `{a}`"))?,
    };
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    let c = compile_path(&path, &[]).map_err(|e| e.to_string())?;
    let m = match c.module {
        Some(m) if !c.has_errors() => m,
        _ => return Err("examples/forager.mbl does not check clean".into()),
    };
    let mut seeds = [1u64; 3];
    let mut teams = Vec::new();
    for &n in &SIZES {
        teams.push(team(&m, n, 1)?);
    }
    let mut total = [Duration::ZERO; 3];
    let mut growth = Vec::with_capacity(rounds);
    for _ in 0..rounds.max(1) {
        let mut spent = [Duration::ZERO; 3];
        for (k, &n) in SIZES.iter().enumerate() {
            for _ in 0..ROBOT_TICKS_PER_ROUND / n {
                if teams[k].now_ms() >= LAST_TICK * 100 {
                    seeds[k] += 1;
                    teams[k] = team(&m, n, seeds[k])?;
                }
                let t = Instant::now();
                teams[k].tick(&mut NoTrace);
                spent[k] += t.elapsed();
            }
            total[k] += spent[k];
        }
        growth.push(spent[2].as_secs_f64() / spent[0].as_secs_f64());
    }
    growth.sort_by(f64::total_cmp);
    let per =
        |k: usize| total[k].as_secs_f64() * 1e6 / (ROBOT_TICKS_PER_ROUND * growth.len()) as f64;
    println!(
        "per robot-tick: 100 robots {:.3} us, 1,000 {:.3} us, 10,000 {:.3} us; growth 100 -> 10,000 {:.2}x",
        per(0),
        per(1),
        per(2),
        per(2) / per(0)
    );
    println!(
        "growth per round ({} rounds): median {:.2}x, quartiles {:.2}x - {:.2}x",
        growth.len(),
        growth[growth.len() / 2],
        growth[growth.len() / 4],
        growth[(3 * growth.len()) / 4]
    );
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
