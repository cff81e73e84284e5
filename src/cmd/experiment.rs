//! `mindartc experiment [PLAN.toml]` and `mindartc merge`: the paper's grid on the simulated
//! team, Tables 1 and 2 beside the paper's, CSV and SVG plots; shards for cluster job arrays.

use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS};
use indicatif::{ProgressBar, ProgressStyle};
use mindart_lang::pipeline::compile_path;
use mindart_runtime::experiment::runner::SimRunner;
use mindart_runtime::experiment::{
    merge_dirs, render_tables, run_to_dir, write_output_with, Plan, Shard,
};
use mindart_runtime::sim::Scenario;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ExperimentArgs {
    /// Plan file (TOML); keys it leaves out take the paper grid's values. Without one, the
    /// embedded default plan: 1, 2, 4 robots x uniform, clumped x none, 18s, 5s, instant
    plan: Option<PathBuf>,
    /// The program to run (the forager by default)
    #[arg(long, default_value = "examples/forager.mbl")]
    program: PathBuf,
    /// Runs per condition (default: the plan's, 20 in the default plan)
    #[arg(long)]
    runs: Option<u32>,
    /// Worker threads (results are identical whatever the number)
    #[arg(long, default_value_t = default_jobs())]
    jobs: usize,
    /// Master seed (default: the plan's)
    #[arg(long)]
    seed: Option<u64>,
    /// Output directory: runs.csv, table1.txt, table2.txt, tables.json, plots/*.svg
    #[arg(long, default_value = "experiment-out")]
    out: PathBuf,
    /// Run only slice K of N of the grid (e.g. `--shard 3/8` in a Slurm job array); combine
    /// the shard directories with `mindartc merge`
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
    /// Simulated-time cap per run in seconds (default: the plan's); censored runs are counted
    #[arg(long)]
    cap: Option<f64>,
    /// No progress bar
    #[arg(long)]
    quiet: bool,
    /// Write into OUT even if it holds files mindartc did not write (they may be replaced)
    #[arg(long)]
    force: bool,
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
    let plan = match &a.plan {
        None => Plan::embedded_default(),
        Some(p) => match mindart_lang::source::read_text(std::path::Path::new(p)) {
            Ok(t) => Plan::from_toml(&t, &p.display().to_string()),
            Err(e) => return usage_error(format!("cannot read {}: {e}", p.display())),
        },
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
    if let Err(e) = plan.validate() {
        return usage_error(e);
    }
    let scenario = match &plan.scenario {
        None => Scenario::default_scenario(),
        Some(p) => match mindart_lang::source::read_text(std::path::Path::new(p)) {
            Ok(text) => match Scenario::from_toml_str(p, &text) {
                Ok(s) => s,
                Err(e) => return usage_error(e),
            },
            Err(e) => return usage_error(format!("cannot read scenario {p}: {e}")),
        },
    };
    let largest = plan.robots.iter().copied().max().unwrap_or(1) as usize;
    if let Err(e) = scenario.check_team(largest) {
        return usage_error(e);
    }
    // One lowered module per localization strategy: the strategy is a param override.
    let mut modules = Vec::new();
    for &loc in &plan.localization {
        let sets: Vec<String> = loc
            .param_overrides()
            .into_iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        let c = match compile_path(&a.program, &sets) {
            Ok(c) => c,
            Err(e) => return usage_error(format!("cannot read {}: {e}", a.program.display())),
        };
        let Some((module, _)) = c.clean() else {
            emit_diagnostics(&c.diagnostics, &c.sources, Format::Human);
            eprintln!(
                "error: {} does not check clean with {}",
                a.program.display(),
                sets.join(" ")
            );
            return EXIT_ERRORS;
        };
        modules.push((loc, module.clone()));
    }
    let runner = SimRunner::new(modules, scenario, plan.cap_s, plan.targets);
    if let Err(e) = runner.validate(&plan.localization) {
        return usage_error(e);
    }
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {elapsed} elapsed, ETA {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    };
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
        print!("{}", render_tables(&results.table1(), &results.table2()));
        println!("wrote {}", a.out.display());
    }
    0
}

pub fn merge(a: MergeArgs) -> u8 {
    let results = match merge_dirs(&a.dirs) {
        Ok(r) => r,
        Err(e) => return usage_error(e),
    };
    if let Err(e) = write_output_with(&results, &a.out, a.force) {
        return usage_error(e);
    }
    print!("{}", render_tables(&results.table1(), &results.table2()));
    println!("wrote {}", a.out.display());
    0
}
