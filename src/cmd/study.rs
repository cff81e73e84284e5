//! `mindartc experiment PLAN.toml` for a plan that names factors or conditions (EXP-20..29):
//! resolve the program and scenario relative to the plan (the embedded forager by default),
//! lower one module per condition, run the jobs (a shard of them, skipping finished ones with
//! `--resume`), write the output; and `merge` of such outputs.

use super::experiment::ExperimentArgs;
use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS};
use indicatif::{ProgressBar, ProgressStyle};
use mindart_lang::pipeline::compile_str;
use mindart_runtime::experiment::study::report::{
    merge, read_dir, resumable_rows, start_output, write_output, StudyResults, PARTIAL,
};
use mindart_runtime::experiment::study::rows;
use mindart_runtime::experiment::study::runner::{Cell, StudyRunner};
use mindart_runtime::experiment::study::StudyPlan;
use mindart_runtime::provenance::content_hash;
use mindart_runtime::sim::Scenario;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The forager, built in, so a plan without `program` runs from any directory.
pub const FORAGER_SRC: &str = include_str!("../../examples/forager.mbl");
/// The name the embedded forager's diagnostics carry.
pub const FORAGER_NAME: &str = "<embedded>/forager.mbl";

/// A program text and the name its diagnostics carry.
pub struct Program {
    pub name: String,
    pub text: String,
}

/// The program a plan names (relative to the plan's directory), `--program` (relative to the
/// working directory), or the embedded forager.
pub fn load_program(
    named: Option<&str>,
    plan_dir: &Path,
    flag: Option<&Path>,
) -> Result<Program, String> {
    let path: Option<PathBuf> = match (flag, named) {
        (Some(f), _) => Some(f.to_path_buf()),
        (None, Some(p)) => Some(plan_dir.join(p)),
        (None, None) => None,
    };
    match path {
        None => Ok(Program {
            name: FORAGER_NAME.into(),
            text: FORAGER_SRC.into(),
        }),
        Some(p) => mindart_lang::source::read_text(&p)
            .map(|text| Program {
                name: p.display().to_string(),
                text,
            })
            .map_err(|e| format!("cannot read the program {}: {e}", p.display())),
    }
}

/// The `--set` pairs of the command line as (key, value).
fn flag_sets(sets: &[String]) -> Result<Vec<(String, String)>, String> {
    sets.iter()
        .map(|kv| {
            kv.split_once('=')
                .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                .ok_or_else(|| format!("--set {kv}: write KEY=VALUE"))
        })
        .collect()
}

pub fn run(a: &ExperimentArgs, plan_path: &Path, text: &str) -> u8 {
    let mut plan = match StudyPlan::from_toml(text, &plan_path.display().to_string()) {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    if let Some(r) = a.runs {
        if r == 0 {
            return usage_error("--runs: at least one run per condition is needed");
        }
        plan.runs = r;
    }
    if let Some(s) = a.seed {
        plan.seed = s;
    }
    if let Some(c) = a.cap {
        if !(c.is_finite() && c > 0.0) {
            return usage_error(format!(
                "--cap: the cap must be a positive, finite number of seconds, got {c}"
            ));
        }
        plan.cap_s = c;
    }
    // `--set` joins the plan's fixed overrides and wins over them (TEAM-0's order).
    match flag_sets(&a.set) {
        Ok(extra) => {
            for (k, v) in extra {
                plan.set.retain(|(x, _)| *x != k);
                plan.set.push((k, v));
            }
        }
        Err(e) => return usage_error(e),
    }
    let plan_dir = plan_path.parent().unwrap_or(Path::new("")).to_path_buf();
    let program = match load_program(plan.program.as_deref(), &plan_dir, a.program.as_deref()) {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    if let Some(p) = &a.program {
        plan.program = Some(p.display().to_string());
    }
    let scenario_text = match &plan.scenario {
        None => None,
        Some(s) => {
            let p = plan_dir.join(s);
            match mindart_lang::source::read_text(&p) {
                Ok(t) => Some((p.display().to_string(), t)),
                Err(e) => {
                    return usage_error(format!("cannot read the scenario {}: {e}", p.display()))
                }
            }
        }
    };
    plan.provenance.program_hash = content_hash(program.text.as_bytes());
    plan.provenance.scenario_hash = scenario_text
        .as_ref()
        .map(|(_, t)| content_hash(t.as_bytes()));
    let base = match &scenario_text {
        None => Scenario::default_scenario(),
        Some((name, t)) => match Scenario::from_toml_str(name, t) {
            Ok(s) => s,
            Err(e) => return usage_error(e),
        },
    };
    // One module and scenario per condition.
    let mut cells = Vec::with_capacity(plan.conditions.len());
    for cond in &plan.conditions {
        let all = cond.all_sets(&plan.set);
        let (scenario_sets, param_sets) = super::run::split_sets(&all);
        let c = compile_str(&program.name, &program.text, &param_sets);
        let Some((module, _)) = c.clean() else {
            emit_diagnostics(&c.diagnostics, &c.sources, Format::Human);
            eprintln!(
                "error: {}: condition `{}` ({}) does not check clean",
                plan_path.display(),
                cond.name,
                if param_sets.is_empty() {
                    "no param overrides".to_string()
                } else {
                    param_sets.join(" ")
                }
            );
            return EXIT_ERRORS;
        };
        let mut scenario = base.clone();
        let pairs: Vec<(&str, &str)> = scenario_sets
            .iter()
            .filter_map(|kv| kv.split_once('='))
            .map(|(k, v)| (k.trim(), v.trim()))
            .collect();
        if !pairs.is_empty() {
            if let Err(e) = scenario.set_all(&pairs) {
                return usage_error(format!("condition `{}`: {e}", cond.name));
            }
        }
        if let Err(e) = scenario.check_team(scenario.robots.count.max(1)) {
            return usage_error(format!("condition `{}`: {e}", cond.name));
        }
        cells.push(Cell {
            module: module.clone(),
            scenario,
        });
    }
    let runner = match StudyRunner::new(&plan, cells) {
        Ok(r) => r,
        Err(e) => return usage_error(format!("{}: {e}", plan_path.display())),
    };
    let metrics = runner.metric_names().to_vec();
    let mine: Vec<_> = plan
        .jobs()
        .into_iter()
        .filter(|j| a.shard.is_none_or(|s| s.contains(j.index)))
        .collect();
    let mut done_rows = Vec::new();
    if a.resume {
        match resumable_rows(&plan, &metrics, &a.out) {
            Ok(r) => done_rows = r,
            Err(e) => return usage_error(e),
        }
        done_rows.retain(|(j, _)| mine.iter().any(|m| m.index == j.index));
    }
    let todo: Vec<_> = mine
        .iter()
        .filter(|j| !done_rows.iter().any(|(d, _)| d.index == j.index))
        .copied()
        .collect();
    // Resuming replaces only a directory mindartc wrote (its marker), never a user's files.
    let ours = a.out.join(mindart_runtime::experiment::MARKER).exists();
    let previous = match start_output(
        &plan,
        &metrics,
        a.shard.is_some(),
        &a.out,
        a.force || (a.resume && ours),
    ) {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    // Finished rows go to the partial file as they come, so a killed run can be resumed.
    let partial_path = a.out.join(PARTIAL);
    let partial = {
        let mut text = rows::header(&metrics);
        text.push('\n');
        for (j, r) in &done_rows {
            text.push_str(&rows::line(&plan, j, r));
            text.push('\n');
        }
        if let Err(e) = super::write_atomic(&partial_path, text.as_bytes()) {
            return usage_error(format!("cannot write {}: {e}", partial_path.display()));
        }
        match std::fs::OpenOptions::new().append(true).open(&partial_path) {
            Ok(f) => Mutex::new(f),
            Err(e) => return usage_error(format!("cannot write {}: {e}", partial_path.display())),
        }
    };
    let bar = progress_bar(a.quiet);
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let append = |job: &mindart_runtime::experiment::study::Job, row: &Vec<Option<f64>>| {
        if let Ok(mut f) = partial.lock() {
            // A failed append only costs a rerun of this job on --resume.
            let _ = writeln!(f, "{}", rows::line(&plan, job, row));
        }
    };
    let resumed = done_rows.len();
    let mut all = runner.execute(&todo, a.jobs.max(1), &append, &progress);
    bar.finish_and_clear();
    all.extend(done_rows);
    all.sort_by_key(|(j, _)| j.index);
    let results = StudyResults {
        plan,
        shard: a.shard,
        metrics,
        rows: all,
    };
    if let Err(e) = write_output(&results, &a.out, &previous) {
        return usage_error(e);
    }
    let counts = format!(
        "{} runs, {resumed} of them kept from before",
        results.rows.len()
    );
    if a.shard.is_some() {
        println!(
            "wrote shard to {} ({counts}); combine the shards with `mindartc merge DIR... --out OUT`",
            a.out.display()
        );
    } else {
        print!("{}", results.render());
        println!("wrote {} ({counts})", a.out.display());
    }
    0
}

pub fn progress_bar(quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(0);
    b.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}

/// Whether a directory holds the output of a plan for any program (its plan echo has a
/// `program_hash`).
pub fn is_study_dir(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("plan.toml"))
        .map(|t| mindart_runtime::experiment::study::is_study(&t))
        .unwrap_or(false)
}

/// `merge` of outputs of a plan for any program.
pub fn merge_dirs(dirs: &[PathBuf], out: &Path, force: bool) -> u8 {
    let mut parts = Vec::new();
    for d in dirs {
        // The columns come from each part's header; merge checks that they agree.
        match read_dir(d, &|_| None) {
            Ok(r) => parts.push((d.display().to_string(), r)),
            Err(e) => return usage_error(e),
        }
    }
    let merged = match merge(&parts) {
        Ok(m) => m,
        Err(e) => return usage_error(e),
    };
    let names = mindart_runtime::experiment::study::report::output_names(&merged.metrics);
    let previous = match mindart_runtime::experiment::claim_dir(out, &names, force) {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    if let Err(e) = write_output(&merged, out, &previous) {
        return usage_error(e);
    }
    print!("{}", merged.render());
    println!("wrote {}", out.display());
    0
}
