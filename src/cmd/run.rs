//! `mindartc run FILE`: the program on a simulated MinDART team (the embedded default scenario
//! unless `--scenario`), with a summary of what the team did.

use super::{emit_diagnostics, usage_error, write_atomic, Format, EXIT_ERRORS};
use mindart_lang::pipeline::compile_path;
use mindart_lang::types::{parse_quantity, Type};
use mindart_runtime::provenance::content_hash;
use mindart_runtime::sim::{write_svg, Layout, Scenario};
use mindart_runtime::team::{run_team, Team, TeamConfig};
use mindart_runtime::trace::{JsonlTrace, NoTrace};
use std::path::PathBuf;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum LayoutArg {
    /// Targets spread over the arena
    Uniform,
    /// All targets in one cache (the paper's "non-uniform")
    Clumped,
}

#[derive(clap::Args)]
pub struct RunArgs {
    /// The program (it must check clean)
    file: PathBuf,
    /// Scenario file (TOML; keys it leaves out keep the embedded default's values)
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
    /// Team size (1 to 1,000,000); shorthand for `--set robots.count=N`, and like every flag
    /// it wins over the scenario file and `--set` (default: the scenario's `robots.count`)
    #[arg(long, value_parser = parse_robots)]
    robots: Option<usize>,
    /// Target layout; shorthand for `--set targets.layout=L` (default: the scenario's)
    #[arg(long, value_enum)]
    layout: Option<LayoutArg>,
    /// Master seed: the same seed gives the same run, byte for byte
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Override a program or platform param (`localize_time=18s`) or, with a dotted key, a
    /// scenario figure (`robots.speed=0.3m/s`; `robots=4` and `layout=clumped` are the
    /// scenario's `robots.count` and `targets.layout`); repeatable, wins over the scenario file
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Stop at this simulated time even if targets remain (e.g. `600s`, `20min`)
    #[arg(long, default_value = "3600s", value_parser = parse_duration_ms)]
    until: u32,
    /// Write the trace as JSON lines: a header record naming everything the events index,
    /// robot poses, program and world events (docs/spec.md, "The trace file")
    #[arg(long, value_name = "FILE.jsonl")]
    trace: Option<PathBuf>,
    /// With `--trace` or `--html`: record the robots' poses and program points every K-th
    /// tick (1 = every tick)
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    trace_every: u64,
    /// Also write the run as one self-contained HTML page that replays it (what `mindartc
    /// replay` makes of the trace; docs/replay.md); works with `--script` too
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Draw the arena, landmarks, home, targets and each robot's path
    #[arg(long, value_name = "FILE.svg")]
    svg: Option<PathBuf>,
    /// Print the summary as JSON on stdout
    #[arg(long)]
    json: bool,
    /// Run one robot on the scripted port instead of the simulator: sensors, op durations,
    /// op results and random draws come from this TOML script (the format of
    /// runtime/src/scripted.rs; `mindartc verify --out` writes such scripts). The script's
    /// `until` and `tick` set the run's length (else `--until`, 100 ms ticks); prints each
    /// behavior's measurements (JSON with `--json`) and writes `--trace`. Programs with
    /// hazard errors (E03xx) run too
    #[arg(long, value_name = "FILE.toml", conflicts_with_all = ["scenario", "svg", "layout"])]
    script: Option<PathBuf>,
}

/// A team size within the resource limit (docs/spec.md), refused before anything is allocated.
fn parse_robots(s: &str) -> Result<usize, String> {
    let max = mindart_runtime::sim::scenario::MAX_ROBOTS;
    match s.trim().parse::<u64>() {
        Ok(n) if n >= 1 && n <= max as u64 => Ok(n as usize),
        _ => Err(format!("a team has 1 to {max} robots, got `{s}`")),
    }
}

/// `600s`, `250ms`, `20min`, `1h`, or a bare number of seconds, to milliseconds (the duration
/// units of MBL, S-4).
pub fn parse_duration_ms(s: &str) -> Result<u32, String> {
    let s = s.trim();
    let bad = || format!("`{s}` is not a duration (write e.g. 600s, 250ms, 20min or 1h)");
    let secs = match s.parse::<f64>() {
        Ok(v) => v,
        Err(_) => match parse_quantity(s) {
            Some((v, Type::Duration)) => v,
            _ => return Err(bad()),
        },
    };
    if !secs.is_finite() || secs < 0.0 {
        return Err(format!("`{s}` must be a non-negative duration"));
    }
    Ok((secs * 1000.0).min(f64::from(u32::MAX)) as u32)
}

/// `--set` pairs split into (scenario overrides, program param overrides): a dotted key, or
/// one of the scenario aliases `robots` and `layout`, is the scenario's.
pub fn split_sets(sets: &[String]) -> (Vec<String>, Vec<String>) {
    sets.iter().cloned().partition(|kv| {
        let key = kv.split('=').next().unwrap_or("").trim();
        key.contains('.') || mindart_runtime::sim::scenario::SET_ALIASES.contains(&key)
    })
}

pub fn run(a: RunArgs) -> u8 {
    let (scenario_sets, param_sets) = split_sets(&a.set);
    let c = match compile_path(&a.file, &param_sets) {
        Ok(c) => c,
        Err(e) => return usage_error(format!("cannot read {}: {e}", a.file.display())),
    };
    emit_diagnostics(&c.diagnostics, &c.sources, Format::Human);
    if let Some(script) = &a.script {
        // A scripted replay runs programs with hazards (E03xx): replaying `verify`'s
        // counterexamples of them is what it is for.
        return match super::run_script::runnable(&c) {
            Some(m) => super::run_script::run(
                &c,
                m,
                script,
                a.until,
                super::run_script::Outputs {
                    trace: a.trace.as_deref(),
                    html: a.html.as_deref(),
                    program: &a.file,
                    json: a.json,
                },
            ),
            None => {
                eprintln!(
                    "error: {}: not run: the program does not compile",
                    a.file.display()
                );
                EXIT_ERRORS
            }
        };
    }
    let Some((module, analysis)) = c.clean() else {
        eprintln!(
            "error: {}: not run: the program does not check clean",
            a.file.display()
        );
        return EXIT_ERRORS;
    };
    let scenario_text = match &a.scenario {
        None => None,
        Some(p) => match mindart_lang::source::read_text(std::path::Path::new(p)) {
            Ok(text) => Some(text),
            Err(e) => return usage_error(format!("cannot read {}: {e}", p.display())),
        },
    };
    let mut scenario = match (&a.scenario, &scenario_text) {
        (Some(p), Some(text)) => match Scenario::from_toml_str(&p.display().to_string(), text) {
            Ok(s) => s,
            Err(e) => return usage_error(e),
        },
        _ => Scenario::default_scenario(),
    };
    for kv in &scenario_sets {
        let Some((k, v)) = kv.split_once('=') else {
            return usage_error(format!("--set {kv}: write KEY=VALUE"));
        };
        if let Err(e) = scenario.set(k.trim(), v.trim()) {
            return usage_error(e);
        }
    }
    // Precedence (docs/spec.md, "Inputs"): embedded default < scenario file < `--set` <
    // explicit flags; a flag the user did not pass leaves the scenario's value alone.
    let robots = a.robots.unwrap_or(scenario.robots.count.max(1));
    let layout = match a.layout {
        Some(LayoutArg::Uniform) => Layout::Uniform,
        Some(LayoutArg::Clumped) => Layout::Clumped,
        None => scenario.targets.layout,
    };
    if let Err(e) = scenario.check_team(robots) {
        return usage_error(e);
    }
    // A trace or page that cannot be written is refused before the run, not after it.
    for path in a.trace.iter().chain(&a.html) {
        if let Err(e) = super::check_writable(path) {
            return usage_error(format!("cannot write {}: {e}", path.display()));
        }
    }
    let cfg = TeamConfig {
        robots,
        layout,
        seed: a.seed,
        until_ms: a.until,
        dt_ms: None,
        record_paths: a.svg.is_some(),
    };
    let result = match (&a.trace, &a.html) {
        (None, None) => run_team(module, &scenario, &cfg, &mut NoTrace),
        (trace, html) => {
            let header = |mut h: serde_json::Value| {
                h["program"]["path"] = serde_json::json!(a.file.display().to_string());
                h["program"]["hash"] = serde_json::json!(super::program_hash(&c));
                h["scenario"]["path"] =
                    serde_json::json!(a.scenario.as_ref().map(|p| p.display().to_string()));
                h["scenario"]["hash"] =
                    serde_json::json!(scenario_text.as_deref().map(|t| content_hash(t.as_bytes())));
                h["scenario"]["set"] = serde_json::json!(scenario_sets);
                h["params_set"] = serde_json::json!(param_sets);
                h["source"] = super::replay::source_header(&c, module);
                h
            };
            let mut buf = JsonlTrace::new(0, Vec::new());
            let r = Team::new(module, &scenario, &cfg).map(|mut team| {
                team.set_trace_every(a.trace_every);
                buf.write_record(&header(team.trace_header()));
                while !team.done() {
                    team.tick(&mut buf);
                }
                team.finish()
            });
            if r.is_ok() {
                let bytes = match buf.finish() {
                    Ok(bytes) => bytes,
                    Err(e) => return usage_error(format!("trace: {e}")),
                };
                if let Some(path) = trace {
                    if let Err(e) = write_atomic(path, &bytes) {
                        return usage_error(format!("cannot write {}: {e}", path.display()));
                    }
                }
                if let Some(path) = html {
                    let code = super::replay::write_page(
                        &String::from_utf8_lossy(&bytes),
                        path,
                        mindart_runtime::replay::DEFAULT_MAX_POSES,
                        "the run's trace",
                    );
                    if code != 0 {
                        return code;
                    }
                }
            }
            r
        }
    };
    let mut run = match result {
        Ok(r) => r,
        Err(e) => return usage_error(e),
    };
    run.report.attach_bounds(analysis);
    if let Some(path) = &a.svg {
        if let Err(e) = write_svg(&run.world, run.world.paths(), path) {
            return usage_error(format!("cannot write {}: {e}", path.display()));
        }
    }
    if a.json {
        println!("{}", run.report.to_json());
    } else {
        print!("{}", run.report.render_text());
    }
    0
}
