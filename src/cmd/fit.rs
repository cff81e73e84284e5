//! `mindartc experiment --fit FIT.toml`: the simulator behind the fit of EXP-17. Builds the
//! evaluation (figures → scenario and params → team runs of the 12 no-localize cells), runs
//! the library's search, predicts the whole grid with the fitted and the default figures, and
//! writes the report, its JSON and the fitted scenario.

use super::experiment::ExperimentArgs;
use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS};
use mindart_lang::ir::Module;
use mindart_lang::pipeline::compile_str;
use mindart_runtime::experiment::fit::{self, FitSpec, Score};
use mindart_runtime::experiment::runner::SimRunner;
use mindart_runtime::experiment::{
    claim_dir, execute, render_tables, write_atomic, Localization, Plan, Results,
};
use mindart_runtime::sim::Scenario;
use std::path::Path;

/// Everything one evaluation needs besides the figures.
struct Setup {
    program: super::study::Program,
    param_sets: Vec<String>,
    scenario: Scenario,
    threads: usize,
    spec: FitSpec,
}

impl Setup {
    /// The scenario and one module per strategy for the figures `values` (`None` = the base
    /// scenario and params, the lab guess).
    fn build(
        &self,
        values: Option<&[f64]>,
        strategies: &[Localization],
    ) -> Result<(Scenario, Vec<(Localization, Module)>), String> {
        let mut scenario = self.scenario.clone();
        let mut sets = self.param_sets.clone();
        if let Some(values) = values {
            let mut pairs: Vec<(String, String)> = Vec::new();
            for (p, &v) in self.spec.params.iter().zip(values) {
                for (k, val) in p.sets(v) {
                    if p.is_scenario() {
                        pairs.push((k, val));
                    } else {
                        sets.push(format!("{k}={val}"));
                    }
                }
            }
            let refs: Vec<(&str, &str)> = pairs
                .iter()
                .map(|(k, v)| (k.as_str(), v.as_str()))
                .collect();
            scenario.set_all(&refs).map_err(|e| e.to_string())?;
        }
        let mut modules = Vec::new();
        for &loc in strategies {
            let mut s = sets.clone();
            s.extend(
                loc.param_overrides()
                    .into_iter()
                    .map(|(k, v)| format!("{k}={v}")),
            );
            let c = compile_str(&self.program.name, &self.program.text, &s);
            let Some((module, _)) = c.clean() else {
                emit_diagnostics(&c.diagnostics, &c.sources, Format::Human);
                return Err(format!(
                    "{} does not check clean for localization `{loc}` with the fitted params",
                    self.program.name
                ));
            };
            modules.push((loc, module.clone()));
        }
        Ok((scenario, modules))
    }

    fn results(&self, values: Option<&[f64]>, plan: &Plan) -> Result<Results, String> {
        let (scenario, modules) = self.build(values, &plan.localization)?;
        let runner = SimRunner::new(modules, scenario, plan.cap_s, plan.targets);
        runner
            .validate(&plan.localization)
            .map_err(|e| e.to_string())?;
        Ok(execute(plan, &runner, None, self.threads, &|_, _| {}))
    }

    /// The whole grid with 20 runs (the test) and the replicates of 5 runs, other seeds.
    fn predict(&self, values: Option<&[f64]>, base: &Plan) -> Result<(Results, Score), String> {
        let main = Plan {
            runs: self.spec.predict_runs,
            seed: self.spec.seed,
            synthesize: false,
            ..base.clone()
        };
        let results = self.results(values, &main)?;
        let mut reps = Vec::new();
        for r in 0..self.spec.replicates {
            let plan = Plan {
                runs: self.spec.replicate_runs,
                seed: self.spec.seed.wrapping_add(1 + u64::from(r)),
                ..main.clone()
            };
            reps.push(self.results(values, &plan)?);
        }
        let score = fit::score(&results, &reps);
        Ok((results, score))
    }
}

pub fn run(a: &ExperimentArgs, fit_path: &Path, plan: Plan, scenario: Scenario) -> u8 {
    let text = match mindart_lang::source::read_text(fit_path) {
        Ok(t) => t,
        Err(e) => return usage_error(format!("cannot read {}: {e}", fit_path.display())),
    };
    let spec = match FitSpec::from_toml(&text, &fit_path.display().to_string()) {
        Ok(s) => s,
        Err(e) => return usage_error(e),
    };
    let program = match super::study::load_program(None, Path::new(""), a.program.as_deref()) {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    let (scenario, param_sets) = match super::experiment::apply_sets(scenario, &a.set) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let names: Vec<String> = ["fit.txt", "fit.json", "paper-fit.toml"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let previous = match claim_dir(&a.out, &names, a.force) {
        Ok(p) => p,
        Err(e) => return usage_error(e),
    };
    let setup = Setup {
        program,
        param_sets,
        scenario,
        threads: a.jobs.max(1),
        spec,
    };
    // Every figure must set cleanly before the search spends any time.
    for values in [
        setup.spec.params.iter().map(|p| p.min).collect::<Vec<_>>(),
        setup.spec.params.iter().map(|p| p.max).collect(),
    ] {
        if let Err(e) = setup.build(Some(&values), &[Localization::None]) {
            return usage_error(format!("{}: {e}", fit_path.display()));
        }
    }
    let fit_plan = setup.spec.fit_plan(&plan);
    let mut failure: Option<String> = None;
    let quiet = a.quiet;
    let search = fit::nelder_mead(
        &setup.spec.params,
        setup.spec.max_evals,
        &mut |v| match setup.results(Some(v), &fit_plan) {
            Ok(r) => {
                let y = fit::objective(&r);
                if !quiet {
                    eprintln!("fit: {v:?} -> {y:.4}");
                }
                y
            }
            Err(e) => {
                failure.get_or_insert(e);
                f64::INFINITY
            }
        },
    );
    if let Some(e) = failure {
        eprintln!("error: {e}");
        return EXIT_ERRORS;
    }
    let best = search.best.values.clone();
    let (lab, lab_score) = match setup.predict(None, &plan) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let (fitted, fit_score) = match setup.predict(Some(&best), &plan) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let mut report = String::new();
    report.push_str(&format!(
        "Fit on the paper's 12 no-localize cells: {} evaluations of {} runs per condition \
         (master seed {}, the same seeds every evaluation), Nelder-Mead on the ranges.\n\n",
        search.history.len(),
        setup.spec.runs,
        setup.spec.seed
    ));
    for (p, v) in setup.spec.params.iter().zip(&best) {
        report.push_str(&format!(
            "  {} = {v}{} (range {} .. {}{}, start {}){}\n",
            p.key,
            p.unit,
            p.min,
            p.max,
            p.unit,
            p.start,
            if p.reason.is_empty() {
                String::new()
            } else {
                format!(": {}", p.reason)
            }
        ));
    }
    report.push_str(&format!(
        "\n  objective (mean ln(simulated/paper)^2 over the 12 cells): start {:.4}, fitted {:.4}\n\n",
        search.start.objective, search.best.objective
    ));
    report.push_str(&fit::render_score(
        "Default scenario (the lab guess):",
        &lab_score,
    ));
    report.push('\n');
    report.push_str(&fit::render_score("Fitted scenario:", &fit_score));
    let better = fit_score.better_on_every_count(&lab_score);
    report.push_str(&format!(
        "\nThe fit is {}better than the default on every count (±25% cells, 20-run stars, \
         replicate stars, findings passed).\n\nFitted prediction ({} runs per condition):\n\n{}",
        if better { "" } else { "not " },
        setup.spec.predict_runs,
        render_tables(&fitted.table1(), &fitted.table2())
    ));
    let header = format!(
        "Fitted by `mindartc experiment --fit {}` on the paper's 12 no-localize cells\n\
         (objective {:.4}, start {:.4}; docs/replication.md), laid over the default scenario.",
        fit_path.display(),
        search.best.objective,
        search.start.objective
    );
    let scenario_text = fit::scenario_toml(&setup.spec.params, &best, &header);
    let json = serde_json::json!({
        "spec": setup.spec,
        "search": search,
        "default": { "score": lab_score, "table1": lab.table1(), "table2": lab.table2() },
        "fitted": { "score": fit_score, "table1": fitted.table1(), "table2": fitted.table2() },
        "fit_better_on_every_count": better,
    });
    let json = serde_json::to_string_pretty(&json).unwrap_or_default() + "\n";
    for (name, body) in [
        ("fit.txt", &report),
        ("fit.json", &json),
        ("paper-fit.toml", &scenario_text),
    ] {
        if let Err(e) = write_atomic(&a.out.join(name), body.as_bytes()) {
            return usage_error(e);
        }
    }
    let written: Vec<std::path::PathBuf> = names.iter().map(|n| a.out.join(n)).collect();
    if let Err(e) = mindart_runtime::experiment::output::finish_dir(&a.out, &previous, &written) {
        return usage_error(e);
    }
    print!("{report}");
    println!("wrote {}", a.out.display());
    0
}
