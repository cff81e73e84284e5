//! What a team run did, for any program: time in each state, behavior starts, final var
//! values, per robot and aggregated over the team (count, mean, percentiles), so a summary of
//! a hundred robots stays a few lines. `TeamReport` (in [`crate::team`]) holds these beside
//! the forager's target metrics; this module builds and renders them.
//!
//! Owns the distribution summary ([`Dist`]), the per-robot record and the rendering of MBL
//! values in reports. Must not know how the numbers were measured (the team runner counts
//! them) nor the world's metrics.

use mindart_lang::ir::{Module, Value};
use mindart_lang::types::{Type, COLORS};
use serde::Serialize;

/// A sample summarized: its size, mean, extremes and nearest-rank percentiles.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Dist {
    pub n: usize,
    pub mean: f64,
    pub min: f64,
    pub p10: f64,
    pub p50: f64,
    pub p90: f64,
    pub max: f64,
}

impl Dist {
    /// `None` for an empty sample; non-finite values are left out.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Dist> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        // Nearest rank: the smallest value with at least p of the sample at or below it.
        let rank = |p: f64| v[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Dist {
            n,
            mean: v.iter().sum::<f64>() / n as f64,
            min: v[0],
            p10: rank(0.1),
            p50: rank(0.5),
            p90: rank(0.9),
            max: v[n - 1],
        })
    }

    /// `mean 12.3, min 10, p10 10, p50 12, p90 14, max 15 (n 4)`, numbers with `prec` decimals.
    pub fn render(&self, prec: usize) -> String {
        format!(
            "mean {:.p$}, min {:.p$}, p10 {:.p$}, p50 {:.p$}, p90 {:.p$}, max {:.p$} (n {})",
            self.mean,
            self.min,
            self.p10,
            self.p50,
            self.p90,
            self.max,
            self.n,
            p = prec
        )
    }
}

/// Time one state was current, over the team.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateTime {
    pub state: String,
    /// Summed over robots, seconds.
    pub total_s: f64,
    /// Per robot, seconds.
    pub per_robot_s: Option<Dist>,
    /// Robots that ended the run in this state.
    pub final_robots: usize,
}

/// One var's final value over the team.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VarFinal {
    pub var: String,
    /// The var's type as MBL writes it.
    #[serde(rename = "type")]
    pub ty: String,
    /// Numeric vars (int, real, quantities in SI units; a stack gives its length): the
    /// distribution over robots.
    pub numeric: Option<Dist>,
    /// Other vars (bool, pos, option, color...): each distinct final value and how many
    /// robots ended with it, most frequent first (at most 10).
    pub values: Vec<(serde_json::Value, usize)>,
}

/// One robot at the end of the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotSummary {
    pub robot: usize,
    pub final_state: String,
    /// When it died (scenario `faults.deaths`), seconds; `None`: alive at the end.
    pub died_s: Option<f64>,
    pub distance_m: f64,
    /// Seconds in each state, in state order.
    pub state_s: Vec<f64>,
    /// Starts of each behavior, in state then source order (as `TeamReport::blocking`).
    pub starts: Vec<u64>,
    /// Deadline misses summed over its behaviors.
    pub deadline_misses: u64,
    /// Final value of each var, in declaration order.
    pub vars: Vec<serde_json::Value>,
}

/// An MBL value as JSON: numbers as numbers (quantities in SI units), bool, `[x, y]` and
/// `[x, y, heading]`, a color's name, `null` for `none`.
pub fn value_json(v: Value) -> serde_json::Value {
    use serde_json::json;
    match v {
        Value::Unit | Value::None => serde_json::Value::Null,
        Value::Bool(b) => json!(b),
        Value::Int(i) => json!(i),
        Value::Num(x) => json!(short(x)),
        Value::Pos(x, y) => json!([short(x), short(y)]),
        Value::Pose(x, y, t) => json!([short(x), short(y), short(t)]),
        Value::Color(c) => json!(COLORS.get(usize::from(c)).copied().unwrap_or("?")),
    }
}

/// An `f32` widened without the noise digits of the widening (`0.1f32` prints as 0.1).
fn short(x: f32) -> f64 {
    format!("{x}").parse().unwrap_or(f64::from(x))
}

/// Whether a var of this type summarizes as numbers (a stack: its length).
fn is_numeric(ty: &Type) -> bool {
    ty.is_numeric() || matches!(ty, Type::Stack(..))
}

/// States, vars and robots of a finished team run. `state_ms[r * states + s]` is robot r's
/// time in state s; `final_state[r]` its state at the end; `vars[r]` its final var values;
/// `starts[r]` its starts per behavior (state then source order).
pub struct RunFacts<'a> {
    pub module: &'a Module,
    pub state_ms: &'a [u32],
    pub final_state: Vec<usize>,
    pub vars: Vec<Vec<Value>>,
    pub starts: Vec<Vec<u64>>,
    pub misses: Vec<u64>,
    pub died_ms: Vec<Option<u32>>,
    pub distance_m: &'a [f64],
}

/// The per-state, per-var and per-robot summaries of a run.
pub fn summarize(f: &RunFacts<'_>) -> (Vec<StateTime>, Vec<VarFinal>, Vec<RobotSummary>) {
    let m = f.module;
    let ns = m.states.len().max(1);
    let robots = f.final_state.len();
    let secs = |ms: u32| f64::from(ms) / 1000.0;
    let states = m
        .states
        .iter()
        .enumerate()
        .map(|(s, st)| {
            let per: Vec<f64> = (0..robots)
                .map(|r| secs(f.state_ms.get(r * ns + s).copied().unwrap_or(0)))
                .collect();
            StateTime {
                state: st.name.clone(),
                total_s: per.iter().sum(),
                per_robot_s: Dist::of(per),
                final_robots: f.final_state.iter().filter(|&&x| x == s).count(),
            }
        })
        .collect();
    let vars = m
        .vars
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let finals = f
                .vars
                .iter()
                .map(|vs| vs.get(i).copied().unwrap_or(Value::None));
            if is_numeric(&v.ty) {
                VarFinal {
                    var: v.name.clone(),
                    ty: v.ty.to_string(),
                    numeric: Dist::of(finals.map(|x| match x {
                        Value::Int(i) => f64::from(i),
                        Value::Num(x) => short(x),
                        _ => f64::NAN,
                    })),
                    values: Vec::new(),
                }
            } else {
                let mut counts: Vec<(serde_json::Value, usize)> = Vec::new();
                for x in finals.map(value_json) {
                    match counts.iter_mut().find(|(k, _)| *k == x) {
                        Some(c) => c.1 += 1,
                        None => counts.push((x, 1)),
                    }
                }
                // Stable: equally frequent values keep the order robots first ended with them.
                counts.sort_by_key(|c| std::cmp::Reverse(c.1));
                counts.truncate(10);
                VarFinal {
                    var: v.name.clone(),
                    ty: v.ty.to_string(),
                    numeric: None,
                    values: counts,
                }
            }
        })
        .collect();
    let per_robot = (0..robots)
        .map(|r| RobotSummary {
            robot: r,
            final_state: m
                .states
                .get(f.final_state[r])
                .map_or_else(String::new, |s| s.name.clone()),
            died_s: f.died_ms.get(r).copied().flatten().map(secs),
            distance_m: f.distance_m.get(r).copied().unwrap_or(0.0),
            state_s: (0..m.states.len())
                .map(|s| secs(f.state_ms.get(r * ns + s).copied().unwrap_or(0)))
                .collect(),
            starts: f.starts.get(r).cloned().unwrap_or_default(),
            deadline_misses: f.misses.get(r).copied().unwrap_or(0),
            vars: f
                .vars
                .get(r)
                .map(|vs| vs.iter().map(|&v| value_json(v)).collect())
                .unwrap_or_default(),
        })
        .collect();
    (states, vars, per_robot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let d = Dist::of((1..=10).map(f64::from)).unwrap_or_else(|| unreachable!());
        assert_eq!((d.n, d.min, d.max), (10, 1.0, 10.0));
        assert_eq!((d.p10, d.p50, d.p90), (1.0, 5.0, 9.0));
        assert!((d.mean - 5.5).abs() < 1e-12);
        assert_eq!(Dist::of([]), None);
        assert_eq!(Dist::of([f64::NAN, 2.0]).map(|d| d.n), Some(1));
    }

    #[test]
    fn values_render_as_plain_json() {
        assert_eq!(value_json(Value::Num(0.1)), serde_json::json!(0.1));
        assert_eq!(value_json(Value::None), serde_json::Value::Null);
        assert_eq!(
            value_json(Value::Pos(1.0, 2.5)),
            serde_json::json!([1.0, 2.5])
        );
    }
}
