//! Calibration that is honest (EXP-17): fit at most five figures the paper does not give, each
//! within a stated range, on the paper's 12 "no localize" cells only, by a seeded Nelder–Mead
//! search with common random numbers; then predict the 36 localization cells out of sample and
//! score the prediction: error per cell, the ±25% count, star agreement like with like (the
//! share of 5-run replicates significant beside the paper's star, and the 20-run test), and the
//! paper's findings F1–F5 as pass or fail.
//!
//! Owns the fit file, the objective, the search and the scoring. Reaches runs only through an
//! evaluation closure (figures → [`Results`]), so the machinery is tested on a fake; the
//! command line supplies the simulator behind it.

use std::collections::HashMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::plan::{seed_value, Ctx};
use super::tables::{paper_figures, Table};
use super::{places, Layout, Localization, Plan, PlanError, Results};

/// The fitted scenario shipped as `--scenario paper-fit` (written by `experiment --fit`).
pub const PAPER_FIT_TOML: &str = include_str!("../../scenarios/paper-fit.toml");

/// At most this many figures are fitted at once.
pub const MAX_PARAMS: usize = 5;
/// Fewer runs per evaluation than this leave the objective too noisy to search.
pub const MIN_RUNS: u32 = 20;

/// One figure to fit: a scenario key (`ir.range`, or the pseudo-key `arena.size`: a square
/// arena centred on the landmarks' line) or a program param (`turn_one_in`), its unit and
/// range, and where the search starts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitParam {
    pub key: String,
    pub min: f64,
    pub max: f64,
    /// Appended to the value when it is set (`"m"`, `"m/s"`, `"deg"`; empty for a count).
    pub unit: String,
    pub start: f64,
    /// Round to a whole number (a count, or an int param).
    pub integer: bool,
    /// Why this range is plausible, shown in the report.
    pub reason: String,
}

impl FitParam {
    /// Whether the key is the scenario's (dotted) rather than the program's.
    pub fn is_scenario(&self) -> bool {
        self.key.contains('.')
    }

    fn value(&self, u: f64) -> f64 {
        let v = self.min + u.clamp(0.0, 1.0) * (self.max - self.min);
        if self.integer {
            v.round()
        } else {
            v
        }
    }

    fn unit_of(&self, v: f64) -> f64 {
        if self.max > self.min {
            (v - self.min) / (self.max - self.min)
        } else {
            0.0
        }
    }

    /// The `KEY=VALUE` pairs that set this figure (`--set` form).
    pub fn sets(&self, v: f64) -> Vec<(String, String)> {
        let lit = |x: f64| format!("{x}{}", self.unit);
        if self.key == "arena.size" {
            let s = lit(v);
            return vec![
                ("arena.width".into(), format!("\"{s}\"")),
                ("arena.height".into(), format!("\"{s}\"")),
                (
                    "arena.origin".into(),
                    format!("[\"0{0}\", \"{1}{0}\"]", self.unit, -v / 2.0),
                ),
            ];
        }
        if self.is_scenario() {
            vec![(self.key.clone(), format!("\"{}\"", lit(v)))]
        } else {
            vec![(self.key.clone(), lit(v))]
        }
    }
}

/// A fit file (EXP-17).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitSpec {
    pub params: Vec<FitParam>,
    /// Runs per no-localize condition per evaluation (at least [`MIN_RUNS`]).
    pub runs: u32,
    /// Master seed of every evaluation: the same seeds each time (common random numbers).
    pub seed: u64,
    /// The search's budget of evaluations.
    pub max_evals: u32,
    /// Runs per condition of the out-of-sample prediction (the 20-run test).
    pub predict_runs: u32,
    /// Replicates of 5 runs each for star agreement like with like, and their size.
    pub replicates: u32,
    pub replicate_runs: u32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParam {
    key: Spanned<String>,
    min: f64,
    max: f64,
    #[serde(default)]
    unit: String,
    start: Option<f64>,
    #[serde(default)]
    integer: bool,
    #[serde(default)]
    reason: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFit {
    param: Option<Spanned<Vec<Spanned<RawParam>>>>,
    runs: Option<Spanned<u32>>,
    seed: Option<Spanned<toml::Value>>,
    max_evals: Option<Spanned<u32>>,
    predict_runs: Option<Spanned<u32>>,
    replicates: Option<Spanned<u32>>,
    replicate_runs: Option<Spanned<u32>>,
}

impl FitSpec {
    /// Parse a fit file; every error names the file, line and column.
    pub fn from_toml(text: &str, origin: &str) -> Result<FitSpec, PlanError> {
        let ctx = Ctx { text, origin };
        let raw: RawFit = toml::from_str(text).map_err(|e| {
            let message: Vec<&str> = e.message().lines().map(str::trim).collect();
            ctx.error(message.join("; "), e.span())
        })?;
        let Some(list) = raw.param else {
            return Err(ctx.error(
                "no `[[param]]`: name the figures to fit (at most five), e.g. \
                 [[param]] key = \"ir.range\" min = 0.4 max = 1.0 unit = \"m\"",
                None,
            ));
        };
        let list_span = list.span();
        let list = list.into_inner();
        if list.is_empty() || list.len() > MAX_PARAMS {
            return Err(ctx.error(
                format!(
                    "`param`: fit between one and {MAX_PARAMS} figures at a time, not {}",
                    list.len()
                ),
                Some(list_span),
            ));
        }
        let mut params: Vec<FitParam> = Vec::new();
        for p in list {
            let span = p.span();
            let p = p.into_inner();
            let key_span = p.key.span();
            let key = p.key.into_inner();
            if params.iter().any(|q| q.key == key) {
                return Err(ctx.error(format!("`{key}` is fitted twice"), Some(key_span)));
            }
            if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
                return Err(ctx.error(
                    format!(
                        "`{key}`: the range needs finite min < max, got {} .. {}",
                        p.min, p.max
                    ),
                    Some(span),
                ));
            }
            let start = p.start.unwrap_or((p.min + p.max) / 2.0);
            if !(p.min..=p.max).contains(&start) {
                return Err(ctx.error(
                    format!("`{key}`: start {start} is outside {} .. {}", p.min, p.max),
                    Some(span),
                ));
            }
            params.push(FitParam {
                key,
                min: p.min,
                max: p.max,
                unit: p.unit,
                start,
                integer: p.integer,
                reason: p.reason,
            });
        }
        let at_least = |key: &str, v: Option<Spanned<u32>>, min: u32, default: u32| match v {
            None => Ok(default),
            Some(v) if *v.get_ref() >= min => Ok(v.into_inner()),
            Some(v) => Err(ctx.error(
                format!("`{key}`: at least {min}, got {}", v.get_ref()),
                Some(v.span()),
            )),
        };
        Ok(FitSpec {
            params,
            runs: at_least("runs", raw.runs, MIN_RUNS, MIN_RUNS)?,
            seed: match raw.seed {
                None => 2002,
                Some(s) => {
                    let span = s.span();
                    seed_value(s.get_ref())
                        .map_err(|m| ctx.error(format!("`seed`: {m}"), Some(span)))?
                }
            },
            max_evals: at_least("max_evals", raw.max_evals, 1, 40)?,
            predict_runs: at_least("predict_runs", raw.predict_runs, 2, 20)?,
            replicates: at_least("replicates", raw.replicates, 1, 12)?,
            replicate_runs: at_least("replicate_runs", raw.replicate_runs, 2, 5)?,
        })
    }

    /// The plan of one evaluation: the paper's grid, "no localize" only.
    pub fn fit_plan(&self, base: &Plan) -> Plan {
        Plan {
            localization: vec![Localization::None],
            runs: self.runs,
            seed: self.seed,
            synthesize: false,
            ..base.clone()
        }
    }
}

/// The 12 in-sample cells' objective: the mean over both tables' "no localize" cells of
/// ln(simulated / paper)². Table 1 counts a censored run at the cap (a lower bound), so a
/// fit cannot hide slow runs behind censoring; a cell with no value scores ln(cap / paper)².
pub fn objective(results: &Results) -> f64 {
    let paper = paper_figures();
    let cap = results.plan.cap_s;
    let mut sum = 0.0;
    let mut n = 0usize;
    for f in paper
        .iter()
        .filter(|f| f.localization == Localization::None)
    {
        let c = super::Condition {
            robots: f.robots,
            layout: f.layout,
            localization: Localization::None,
        };
        let values: Vec<f64> = results
            .outcomes_of(&c)
            .filter_map(|o| {
                if f.table == 1 {
                    Some(o.last_return_s.unwrap_or(cap))
                } else {
                    o.mean_drop_to_grab_s()
                }
            })
            .collect();
        if results.outcomes_of(&c).next().is_none() {
            continue;
        }
        let mean = if values.is_empty() {
            cap
        } else {
            values.iter().sum::<f64>() / values.len() as f64
        };
        sum += (mean.max(1e-9) / f.seconds).ln().powi(2);
        n += 1;
    }
    if n == 0 {
        f64::INFINITY
    } else {
        sum / n as f64
    }
}

/// One evaluation of the search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    pub values: Vec<f64>,
    pub objective: f64,
}

/// What the search found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Search {
    pub start: Evaluation,
    pub best: Evaluation,
    /// Every evaluation in the order made (repeats of a rounded point are not rerun).
    pub history: Vec<Evaluation>,
}

/// Nelder–Mead on the unit cube of the ranges (reflection 1, expansion 2, contraction ½,
/// shrink ½; points clamped into the ranges), from the start point with a first simplex of
/// steps of a quarter range, for at most `max_evals` evaluations of `eval`. Deterministic:
/// the runs behind `eval` have the same seeds every time, so two points differ only by their
/// figures.
pub fn nelder_mead(
    params: &[FitParam],
    max_evals: u32,
    eval: &mut dyn FnMut(&[f64]) -> f64,
) -> Search {
    let d = params.len();
    let mut memo: HashMap<Vec<u64>, f64> = HashMap::new();
    let mut history: Vec<Evaluation> = Vec::new();
    let mut f = |u: &[f64], history: &mut Vec<Evaluation>| -> f64 {
        let values: Vec<f64> = params.iter().zip(u).map(|(p, &x)| p.value(x)).collect();
        let key: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        if let Some(&y) = memo.get(&key) {
            return y;
        }
        if history.len() >= max_evals as usize {
            return f64::INFINITY;
        }
        let y = eval(&values);
        let y = if y.is_nan() { f64::INFINITY } else { y };
        memo.insert(key, y);
        history.push(Evaluation {
            values,
            objective: y,
        });
        y
    };
    let clamp = |v: Vec<f64>| -> Vec<f64> { v.into_iter().map(|x| x.clamp(0.0, 1.0)).collect() };
    let x0: Vec<f64> = params.iter().map(|p| p.unit_of(p.start)).collect();
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(d + 1);
    let y0 = f(&x0, &mut history);
    simplex.push((x0.clone(), y0));
    for i in 0..d {
        let mut x = x0.clone();
        x[i] = if x[i] + 0.25 <= 1.0 {
            x[i] + 0.25
        } else {
            x[i] - 0.25
        };
        let y = f(&x, &mut history);
        simplex.push((x, y));
    }
    while history.len() < max_evals as usize {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread = simplex[d].1 - simplex[0].1;
        if spread.abs() < 1e-6 && history.len() > d + 1 {
            break;
        }
        let centroid: Vec<f64> = (0..d)
            .map(|j| simplex[..d].iter().map(|(x, _)| x[j]).sum::<f64>() / d as f64)
            .collect();
        let toward = |t: f64, from: &[f64]| -> Vec<f64> {
            clamp(
                centroid
                    .iter()
                    .zip(from)
                    .map(|(c, w)| c + t * (w - c))
                    .collect(),
            )
        };
        let worst = simplex[d].0.clone();
        let xr = toward(-1.0, &worst);
        let yr = f(&xr, &mut history);
        if yr < simplex[0].1 {
            let xe = toward(-2.0, &worst);
            let ye = f(&xe, &mut history);
            simplex[d] = if ye < yr { (xe, ye) } else { (xr, yr) };
        } else if yr < simplex[d - 1].1 {
            simplex[d] = (xr, yr);
        } else {
            let (xc, yc) = if yr < simplex[d].1 {
                let xc = toward(-0.5, &worst);
                let yc = f(&xc, &mut history);
                (xc, yc)
            } else {
                let xc = toward(0.5, &worst);
                let yc = f(&xc, &mut history);
                (xc, yc)
            };
            if yc < simplex[d].1.min(yr) {
                simplex[d] = (xc, yc);
            } else {
                let best = simplex[0].0.clone();
                for vertex in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> = best
                        .iter()
                        .zip(&vertex.0)
                        .map(|(b, w)| b + 0.5 * (w - b))
                        .collect();
                    let y = f(&x, &mut history);
                    *vertex = (x, y);
                }
            }
        }
    }
    let start = history.first().cloned().unwrap_or(Evaluation {
        values: Vec::new(),
        objective: f64::INFINITY,
    });
    let best = history
        .iter()
        .min_by(|a, b| a.objective.total_cmp(&b.objective))
        .cloned()
        .unwrap_or_else(|| start.clone());
    Search {
        start,
        best,
        history,
    }
}

/// One cell of the paper's tables scored against a prediction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellScore {
    pub table: u8,
    pub localization: Localization,
    pub layout: Layout,
    pub robots: u32,
    pub paper: f64,
    pub paper_star: Option<bool>,
    pub simulated: Option<f64>,
    /// simulated / paper − 1.
    pub error: Option<f64>,
    /// Fitted on ("no localize") or predicted.
    pub in_sample: bool,
    /// The 20-run test's star.
    pub star: Option<bool>,
    /// The share of the replicates of 5 runs that are significant.
    pub replicate_share: Option<f64>,
}

impl CellScore {
    pub fn within_25(&self) -> bool {
        self.error.is_some_and(|e| e.abs() <= 0.25)
    }
    /// The 20-run star agrees with the paper's (localization cells only).
    pub fn star_agrees(&self) -> Option<bool> {
        Some(self.star? == self.paper_star?)
    }
    /// The replicates agree: significant in at least half of them exactly when the paper's
    /// cell is starred.
    pub fn replicates_agree(&self) -> Option<bool> {
        Some((self.replicate_share? >= 0.5) == self.paper_star?)
    }
}

/// The paper's findings, pass or fail, as `docs/replication.md` states them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    pub id: &'static str,
    pub claim: &'static str,
    pub pass: bool,
    pub evidence: String,
}

/// A prediction scored against the paper.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    pub cells: Vec<CellScore>,
    pub within_25_in: usize,
    pub within_25_out: usize,
    pub stars_agree: usize,
    pub replicates_agree: usize,
    pub starred_cells: usize,
    pub findings: Vec<Finding>,
}

impl Score {
    pub fn findings_passed(&self) -> usize {
        self.findings.iter().filter(|f| f.pass).count()
    }
    /// Whether this score is at least as good as `other` on every count and better on one.
    pub fn better_on_every_count(&self, other: &Score) -> bool {
        let a = [
            self.within_25_in + self.within_25_out,
            self.stars_agree,
            self.replicates_agree,
            self.findings_passed(),
        ];
        let b = [
            other.within_25_in + other.within_25_out,
            other.stars_agree,
            other.replicates_agree,
            other.findings_passed(),
        ];
        a.iter().zip(&b).all(|(x, y)| x >= y) && a != b
    }
}

fn mean_of(t: &Table, l: Localization, layout: Layout, robots: u32) -> Option<f64> {
    t.cell(l, layout, robots).and_then(|c| c.mean)
}

/// Score a full-grid prediction (`main`, the 20-run test) and its replicates (each a full
/// grid of few runs, other seeds) against the paper's 48 figures, and judge F1–F5.
pub fn score(main: &Results, replicates: &[Results]) -> Score {
    let (t1, t2) = (main.table1(), main.table2());
    let reps: Vec<(Table, Table)> = replicates
        .iter()
        .map(|r| (r.table1(), r.table2()))
        .collect();
    let mut cells = Vec::new();
    for f in paper_figures() {
        let t = if f.table == 1 { &t1 } else { &t2 };
        let pick = |p: &'_ (Table, Table)| -> Table {
            if f.table == 1 {
                p.0.clone()
            } else {
                p.1.clone()
            }
        };
        let Some(c) = t.cell(f.localization, f.layout, f.robots) else {
            continue;
        };
        let shares: Vec<bool> = reps
            .iter()
            .filter_map(|p| {
                pick(p)
                    .cell(f.localization, f.layout, f.robots)
                    .map(|c| c.significant)
            })
            .collect();
        let base = f.localization == Localization::None;
        cells.push(CellScore {
            table: f.table,
            localization: f.localization,
            layout: f.layout,
            robots: f.robots,
            paper: f.seconds,
            paper_star: f.significant,
            simulated: c.mean,
            error: c.mean.map(|m| m / f.seconds - 1.0),
            in_sample: base,
            star: (!base).then_some(c.significant),
            replicate_share: (!base && !shares.is_empty())
                .then(|| shares.iter().filter(|&&s| s).count() as f64 / shares.len() as f64),
        });
    }
    let count = |p: &dyn Fn(&CellScore) -> bool| cells.iter().filter(|c| p(c)).count();
    let within_25_in = count(&|c| c.in_sample && c.within_25());
    let within_25_out = count(&|c| !c.in_sample && c.within_25());
    let stars_agree = count(&|c| c.star_agrees() == Some(true));
    let replicates_agree = count(&|c| c.replicates_agree() == Some(true));
    let starred_cells = count(&|c| c.paper_star.is_some());
    let findings = findings(main, &t1, &t2);
    Score {
        cells,
        within_25_in,
        within_25_out,
        stars_agree,
        replicates_agree,
        starred_cells,
        findings,
    }
}

fn findings(main: &Results, t1: &Table, t2: &Table) -> Vec<Finding> {
    use Layout::{Clumped, Uniform};
    use Localization::{Instant, None as NoLoc, Secs18, Secs5};
    let robots = [1u32, 2, 4];
    let m = |l, layout, r| mean_of(t1, l, layout, r);
    let s = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.0}"));
    let f1: Vec<String> = robots
        .iter()
        .map(|&r| {
            format!(
                "{r} robot(s) {} vs {} s",
                s(m(NoLoc, Uniform, r)),
                s(m(NoLoc, Clumped, r))
            )
        })
        .collect();
    let f1_pass = robots.iter().all(
        |&r| matches!((m(NoLoc, Uniform, r), m(NoLoc, Clumped, r)), (Some(u), Some(c)) if u < c),
    );
    let diminishing = |layout| match (
        m(NoLoc, layout, 1),
        m(NoLoc, layout, 2),
        m(NoLoc, layout, 4),
    ) {
        (Some(a), Some(b), Some(c)) => a > b && b > c && c > b / 2.0,
        _ => false,
    };
    let f2_pass = diminishing(Uniform) && diminishing(Clumped);
    let starred = |t: &Table, l, layout| {
        robots
            .iter()
            .filter(|&&r| t.cell(l, layout, r).is_some_and(|c| c.significant))
            .count()
    };
    let fast_clumped: usize = [Secs5, Instant]
        .iter()
        .map(|&l| starred(t1, l, Clumped) + starred(t2, l, Clumped))
        .sum();
    let uniform_any: usize = [Secs18, Secs5, Instant]
        .iter()
        .map(|&l| starred(t1, l, Uniform) + starred(t2, l, Uniform))
        .sum();
    let slow: usize = [Uniform, Clumped]
        .iter()
        .map(|&layout| starred(t1, Secs18, layout) + starred(t2, Secs18, layout))
        .sum();
    let rows = places::by_condition(main);
    let rate = |layout| {
        rows.iter()
            .find(|r| r.layout == layout && r.robots == 4 && r.localization == NoLoc)
            .map(|r| {
                let minutes: f64 = main
                    .outcomes_of(&super::Condition {
                        robots: 4,
                        layout,
                        localization: NoLoc,
                    })
                    .map(|o| o.sim_time_s / 60.0)
                    .sum::<f64>()
                    / r.runs.max(1) as f64;
                (r.total / minutes.max(1e-9), r.cache, r.total)
            })
    };
    let (f5_pass, f5_evidence) = match (rate(Uniform), rate(Clumped)) {
        (Some(u), Some(c)) => (
            c.0 > u.0 && c.1 > 0.0,
            format!(
                "4 robots, no localize: {:.2} contacts/min clumped ({:.1} of {:.1} per run at the cache) vs {:.2} uniform",
                c.0, c.1, c.2, u.0
            ),
        ),
        _ => (false, "no 4-robot no-localize runs".to_string()),
    };
    vec![
        Finding {
            id: "F1",
            claim: "uniform is faster than clumped without localization (Table 1, every team size)",
            pass: f1_pass,
            evidence: f1.join("; "),
        },
        Finding {
            id: "F2",
            claim: "diminishing returns: Table 1 falls from 1 to 2 to 4 robots, but 4 robots take more than half of 2's time",
            pass: f2_pass,
            evidence: format!(
                "uniform {} s, clumped {} s",
                robots.map(|r| s(m(NoLoc, Uniform, r))).join(" → "),
                robots.map(|r| s(m(NoLoc, Clumped, r))).join(" → ")
            ),
        },
        Finding {
            id: "F3",
            claim: "fast (5 s, instant) localization pays off with clumped targets, no strategy with uniform ones",
            pass: fast_clumped > 0 && uniform_any == 0,
            evidence: format!("{fast_clumped} clumped 5s/instant cells starred, {uniform_any} uniform cells starred"),
        },
        Finding {
            id: "F4",
            claim: "18 s localization is statistically no better than random search",
            pass: slow == 0,
            evidence: format!("{slow} of 12 18s cells starred"),
        },
        Finding {
            id: "F5",
            claim: "robots interfere around a cache: more contacts per minute clumped than uniform (4 robots), some at the cache",
            pass: f5_pass,
            evidence: f5_evidence,
        },
    ]
}

/// The score as text: the counts, the findings and one line per cell.
pub fn render_score(title: &str, s: &Score) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{title}");
    let _ = writeln!(
        out,
        "  within ±25% of the paper: {} of 12 in sample (no localize), {} of 36 out of sample",
        s.within_25_in, s.within_25_out
    );
    let _ = writeln!(
        out,
        "  stars agreeing with the paper's: {} of {} (20-run test), {} of {} (significant in at least half of the 5-run replicates)",
        s.stars_agree, s.starred_cells, s.replicates_agree, s.starred_cells
    );
    for f in &s.findings {
        let _ = writeln!(
            out,
            "  {} {}: {} ({})",
            f.id,
            if f.pass { "pass" } else { "FAIL" },
            f.claim,
            f.evidence
        );
    }
    let _ = writeln!(
        out,
        "\n  table | localization | layout  | robots | paper  | simulated | error | star (paper) | replicates"
    );
    for c in &s.cells {
        let _ = writeln!(
            out,
            "  {:>5} | {:<12} | {:<7} | {:>6} | {:>6.0} | {:>9} | {:>5} | {:<12} | {}",
            c.table,
            c.localization.as_str(),
            c.layout.as_str(),
            c.robots,
            c.paper,
            c.simulated.map_or("-".into(), |v| format!("{v:.0}")),
            c.error
                .map_or("-".into(), |e| format!("{:+.0}%", e * 100.0)),
            match (c.star, c.paper_star) {
                (Some(a), Some(b)) => format!("{} ({})", yes(a), yes(b)),
                _ => "fitted".to_string(),
            },
            c.replicate_share
                .map_or(String::new(), |v| format!("{:.0}%", v * 100.0)),
        );
    }
    out
}

fn yes(b: bool) -> &'static str {
    if b {
        "*"
    } else {
        "-"
    }
}

/// The fitted figures as a scenario file's overrides (program params as comments: they are
/// `--set` values, not scenario keys).
pub fn scenario_toml(params: &[FitParam], values: &[f64], header: &str) -> String {
    let mut sections: Vec<(String, Vec<String>)> = Vec::new();
    let mut program = Vec::new();
    for (p, &v) in params.iter().zip(values) {
        for (k, val) in p.sets(v) {
            match k.split_once('.') {
                Some((section, key)) => {
                    let line = format!("{key} = {val}");
                    match sections.iter_mut().find(|(s, _)| s == section) {
                        Some((_, lines)) => lines.push(line),
                        None => sections.push((section.to_string(), vec![line])),
                    }
                }
                None => program.push(format!("# --set {k}={val}")),
            }
        }
    }
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    for line in program {
        let _ = writeln!(s, "{line}");
    }
    for (section, lines) in sections {
        let _ = writeln!(s, "\n[{section}]");
        for l in lines {
            let _ = writeln!(s, "{l}");
        }
    }
    s
}

#[cfg(test)]
mod tests {
    //! EXP-17: the fit machinery on a tiny, deterministic budget.
    use super::*;

    fn param(key: &str, min: f64, max: f64, start: f64) -> FitParam {
        FitParam {
            key: key.into(),
            min,
            max,
            unit: "m".into(),
            start,
            integer: false,
            reason: String::new(),
        }
    }

    #[test]
    fn exp17_nelder_mead_finds_a_bowls_minimum_within_budget() {
        let ps = [param("a.x", 0.0, 10.0, 2.0), param("a.y", -5.0, 5.0, 4.0)];
        let mut calls = 0;
        let s = nelder_mead(&ps, 60, &mut |v| {
            calls += 1;
            (v[0] - 7.0).powi(2) + (v[1] + 1.0).powi(2)
        });
        assert!(calls <= 60 && s.history.len() == calls);
        assert!((s.best.values[0] - 7.0).abs() < 0.3, "{:?}", s.best);
        assert!((s.best.values[1] + 1.0).abs() < 0.3, "{:?}", s.best);
        assert_eq!(s.start.values, vec![2.0, 4.0]);
        // Deterministic: the same search twice gives the same history.
        let again = nelder_mead(&ps, 60, &mut |v| {
            (v[0] - 7.0).powi(2) + (v[1] + 1.0).powi(2)
        });
        assert_eq!(again, s);
    }

    #[test]
    fn exp17_search_stays_in_range_and_rounds_integers() {
        let mut p = param("turn_one_in", 2.0, 16.0, 8.0);
        p.integer = true;
        p.unit = String::new();
        let s = nelder_mead(&[p], 12, &mut |v| -v[0]);
        assert!(s
            .history
            .iter()
            .all(|e| (2.0..=16.0).contains(&e.values[0]) && e.values[0].fract() == 0.0));
        assert_eq!(s.best.values, vec![16.0]);
    }

    #[test]
    fn exp17_fit_file_errors_are_located() {
        let e = FitSpec::from_toml(
            "runs = 5\n[[param]]\nkey = \"ir.range\"\nmin = 0.4\nmax = 1.0\n",
            "fit.toml",
        )
        .unwrap_err();
        assert_eq!(
            (e.line, e.message.contains("at least 20")),
            (1, true),
            "{e}"
        );
        let e = FitSpec::from_toml(
            "[[param]]\nkey = \"ir.range\"\nmin = 1.0\nmax = 0.4\n",
            "fit.toml",
        )
        .unwrap_err();
        assert!(e.message.contains("min < max"), "{e}");
        let six: String = (0..6)
            .map(|i| format!("[[param]]\nkey = \"k{i}\"\nmin = 0\nmax = 1\n"))
            .collect();
        let e = FitSpec::from_toml(&six, "fit.toml").unwrap_err();
        assert!(
            e.message.contains("at most") || e.message.contains("between one and 5"),
            "{e}"
        );
        let ok = FitSpec::from_toml(
            "max_evals = 3\n[[param]]\nkey = \"arena.size\"\nmin = 6\nmax = 14\nunit = \"m\"\nstart = 8\n",
            "fit.toml",
        )
        .unwrap();
        assert_eq!((ok.runs, ok.max_evals, ok.params[0].start), (20, 3, 8.0));
        assert_eq!(
            ok.params[0].sets(10.0),
            vec![
                ("arena.width".to_string(), "\"10m\"".to_string()),
                ("arena.height".to_string(), "\"10m\"".to_string()),
                ("arena.origin".to_string(), "[\"0m\", \"-5m\"]".to_string()),
            ]
        );
    }
}
