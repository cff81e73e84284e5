//! `mindartc experiment [PLAN.toml]` and `mindartc merge`: the paper's grid on the simulated
//! team, Tables 1 and 2 beside the paper's, CSV and SVG plots; shards for cluster job arrays.
//! Plans for any program (factors, conditions) are `study`'s; `--emit-slurm` is `cluster`'s.

use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS};
use mindart_lang::pipeline::compile_str;
use mindart_runtime::experiment::runner::SimRunner;
use mindart_runtime::experiment::{
    merge_dirs, render_tables, run_to_dir, write_output_with, Plan, Shard,
};
use mindart_runtime::provenance::content_hash;
use mindart_runtime::sim::Scenario;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ExperimentArgs {
    /// Plan file (TOML). A plan with `factors` or `conditions` (or `program`) runs any program
    /// (docs/spec.md, EXP-20); otherwise it is the paper's grid, keys it leaves out taking the
    /// paper's values. Without one, the embedded paper plan: 1, 2, 4 robots x uniform, clumped
    /// x none, 18s, 5s, instant
    pub plan: Option<PathBuf>,
    /// The program to run, relative to the working directory (default: the plan's
    /// `program`, relative to the plan, else the embedded forager)
    #[arg(long)]
    pub program: Option<PathBuf>,
    /// Runs per condition (default: the plan's, 20 in the default plan)
    #[arg(long)]
    pub runs: Option<u32>,
    /// Worker threads (results are identical whatever the number)
    #[arg(long, default_value_t = default_jobs())]
    pub jobs: usize,
    /// Master seed (default: the plan's)
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output directory: runs.csv, plan.toml, tables and plots/*.svg
    #[arg(long, default_value = "experiment-out")]
    pub out: PathBuf,
    /// Run only slice K of N of the jobs (e.g. `--shard 3/8` in a Slurm job array); combine
    /// the shard directories with `mindartc merge`
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Simulated-time cap per run in seconds (default: the plan's); censored runs are counted
    #[arg(long)]
    pub cap: Option<f64>,
    /// Override a program param or scenario key in every run (as `run --set`; wins over the
    /// plan's `set`); repeatable
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Keep the runs OUT already holds for this plan, program and scenario, and run only the
    /// missing ones (a plan with factors or conditions)
    #[arg(long)]
    pub resume: bool,
    /// Write a Slurm job array (one task per shard, then a merge job with `afterok`) and a
    /// GNU parallel command file into DIR, and run nothing (docs/replication.md)
    #[arg(long, value_name = "DIR")]
    pub emit_slurm: Option<PathBuf>,
    /// With --emit-slurm: the number of shards
    #[arg(long, value_name = "N", default_value_t = 8, requires = "emit_slurm", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub shards: u32,
    /// Also derive the 5s and instant rows from the 18s runs as the paper did (13 s or 18 s
    /// off every pick-up and drop-off per earlier localization), print and write them beside
    /// the simulated rows with the difference per cell (docs/spec.md, EXP-15)
    #[arg(long)]
    pub synthesize: bool,
    /// Fit at most five figures the paper does not give on its 12 no-localize cells, then
    /// predict the 36 localization cells out of sample and score both the fit and the default
    /// scenario (docs/spec.md, EXP-17; example: examples/paper-fit.toml)
    #[arg(long, value_name = "FIT.toml", conflicts_with_all = ["shard", "emit_slurm", "resume"])]
    pub fit: Option<PathBuf>,
    /// The scenario: `paper-fit` (the fitted figures, EXP-17), `default`, or a scenario file;
    /// wins over the plan's `scenario`
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    /// No progress bar
    #[arg(long)]
    pub quiet: bool,
    /// Write into OUT even if it holds files mindartc did not write (they may be replaced)
    #[arg(long)]
    pub force: bool,
}

fn default_jobs() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Shard output directories (from `experiment --shard K/N`)
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write the merged output
    #[arg(long, default_value = "experiment-out")]
    out: PathBuf,
    /// Write into OUT even if it holds files mindartc did not write (they may be replaced)
    #[arg(long)]
    force: bool,
}

pub fn run(a: ExperimentArgs) -> u8 {
    if let Some(dir) = &a.emit_slurm {
        return super::cluster::emit(&a, dir);
    }
    let text = match &a.plan {
        None => None,
        Some(p) => match mindart_lang::source::read_text(std::path::Path::new(p)) {
            Ok(t) => Some(t),
            Err(e) => return usage_error(format!("cannot read {}: {e}", p.display())),
        },
    };
    if let (Some(p), Some(t)) = (&a.plan, &text) {
        if mindart_runtime::experiment::study::is_study(t) {
            if a.fit.is_some() || a.scenario.is_some() || a.synthesize {
                return usage_error(
                    "--fit, --scenario and --synthesize work with the paper's grid; a plan with \
                     `factors` or `conditions` names its scenario with its `scenario` key \
                     (docs/spec.md, EXP-17, EXP-20)",
                );
            }
            return super::study::run(&a, p, t);
        }
    }
    if a.resume {
        return usage_error(
            "--resume works with plans that name `factors` or `conditions` (docs/spec.md, EXP-28)",
        );
    }
    let plan = match (&a.plan, &text) {
        (Some(p), Some(t)) => Plan::from_toml(t, &p.display().to_string()),
        _ => Plan::embedded_default(),
    };
    let mut plan = match plan {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    if let Some(r) = a.runs {
        plan.runs = r;
    }
    if let Some(s) = a.seed {
        plan.seed = s;
    }
    if let Some(c) = a.cap {
        plan.cap_s = c;
    }
    plan.synthesize |= a.synthesize;
    if let Err(e) = plan.validate() {
        return usage_error(e);
    }
    if let Some(s) = &a.scenario {
        plan.scenario = (s != "default").then(|| s.clone());
    }
    let scenario = match load_scenario(&mut plan) {
        Ok(s) => s,
        Err(e) => return usage_error(e),
    };
    let largest = plan.robots.iter().copied().max().unwrap_or(1) as usize;
    if let Err(e) = scenario.check_team(largest) {
        return usage_error(e);
    }
    if let Some(fit) = &a.fit {
        return super::fit::run(&a, fit, plan, scenario);
    }
    let program =
        match super::study::load_program(None, std::path::Path::new(""), a.program.as_deref()) {
            Ok(p) => p,
            Err(e) => return usage_error(e),
        };
    plan.program = a.program.as_ref().map(|p| p.display().to_string());
    plan.program_hash = Some(content_hash(program.text.as_bytes()));
    let (scenario, param_sets) = match super::experiment::apply_sets(scenario, &a.set) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    // One lowered module per localization strategy: the strategy is a param override.
    let mut modules = Vec::new();
    for &loc in &plan.localization {
        let mut sets: Vec<String> = param_sets.clone();
        sets.extend(
            loc.param_overrides()
                .into_iter()
                .map(|(k, v)| format!("{k}={v}")),
        );
        let c = compile_str(&program.name, &program.text, &sets);
        let Some((module, _)) = c.clean() else {
            emit_diagnostics(&c.diagnostics, &c.sources, Format::Human);
            if c.diagnostics.iter().any(|d| d.code == "E0601") {
                eprintln!(
                    "error: {}: the paper's plan selects the localization strategy `{loc}` through \
                     the params `no_localize` and `localize_time`, which this program does not \
                     declare; for another program write a plan with `factors` or `conditions` \
                     (docs/spec.md, EXP-20; example: examples/patrol-plan.toml)",
                    program.name
                );
            } else {
                eprintln!(
                    "error: {} does not check clean for localization `{loc}`",
                    program.name
                );
            }
            return EXIT_ERRORS;
        };
        modules.push((loc, module.clone()));
    }
    let runner = SimRunner::new(modules, scenario, plan.cap_s, plan.targets);
    if let Err(e) = runner.validate(&plan.localization) {
        return usage_error(e);
    }
    let bar = super::study::progress_bar(a.quiet);
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let results = match run_to_dir(
        &plan,
        &runner,
        a.shard,
        a.jobs.max(1),
        &a.out,
        a.force,
        &progress,
    ) {
        Ok(r) => r,
        Err(e) => return usage_error(e),
    };
    bar.finish_and_clear();
    if a.shard.is_some() {
        println!(
            "wrote shard to {}; combine the shards with `mindartc merge DIR... --out OUT`",
            a.out.display()
        );
    } else {
        print_results(&results);
        println!("wrote {}", a.out.display());
    }
    0
}

/// `--set` split as `run --set` does: the scenario's keys applied to `scenario`, the program
/// params returned as `KEY=VALUE` for the compiler.
pub fn apply_sets(
    mut scenario: Scenario,
    sets: &[String],
) -> Result<(Scenario, Vec<String>), String> {
    let (scenario_sets, param_sets) = super::run::split_sets(sets);
    for kv in &scenario_sets {
        let Some((k, v)) = kv.split_once('=') else {
            return Err(format!("--set {kv}: write KEY=VALUE"));
        };
        scenario
            .set(k.trim(), v.trim())
            .map_err(|e| e.to_string())?;
    }
    Ok((scenario, param_sets))
}

/// The plan's scenario: the embedded default, the named `paper-fit`, or a file (whose content
/// hash the plan records).
pub fn load_scenario(plan: &mut Plan) -> Result<Scenario, String> {
    use mindart_runtime::experiment::fit::PAPER_FIT_TOML;
    match plan.scenario.clone() {
        None => Ok(Scenario::default_scenario()),
        Some(name) if name == "paper-fit" => {
            plan.scenario_hash = Some(content_hash(PAPER_FIT_TOML.as_bytes()));
            Scenario::from_toml_str("paper-fit", PAPER_FIT_TOML).map_err(|e| e.to_string())
        }
        Some(p) => match mindart_lang::source::read_text(std::path::Path::new(&p)) {
            Ok(text) => {
                let s = Scenario::from_toml_str(&p, &text).map_err(|e| e.to_string())?;
                plan.scenario_hash = Some(content_hash(text.as_bytes()));
                Ok(s)
            }
            Err(e) => Err(format!("cannot read scenario {p}: {e}")),
        },
    }
}

/// Both tables; with the plan's `synthesize`, the synthesized ones and their difference from
/// the simulated rows; and the contacts by place.
fn print_results(results: &mindart_runtime::experiment::Results) {
    use mindart_runtime::experiment::{places, synthesis};
    print!("{}", render_tables(&results.table1(), &results.table2()));
    if results.plan.synthesize {
        // The output was written, so the synthesis succeeded there and succeeds here.
        if let (Ok((t1, t2)), Ok(d)) = (
            synthesis::synthesized_tables(results),
            synthesis::differences(results),
        ) {
            print!(
                "\n{}\n{}",
                render_tables(&t1, &t2),
                synthesis::render_differences(&d)
            );
        }
    }
    print!("\n{}", places::render(&places::by_condition(results)));
}

pub fn merge(a: MergeArgs) -> u8 {
    if a.dirs.iter().any(|d| super::study::is_study_dir(d)) {
        return super::study::merge_dirs(&a.dirs, &a.out, a.force);
    }
    let results = match merge_dirs(&a.dirs) {
        Ok(r) => r,
        Err(e) => return usage_error(e),
    };
    if let Err(e) = write_output_with(&results, &a.out, a.force) {
        return usage_error(e);
    }
    print_results(&results);
    println!("wrote {}", a.out.display());
    0
}
