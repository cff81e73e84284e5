//! What a replay of a run needs that the program's event trace does not say: where each
//! robot's program is (state, the behavior holding the robot, its pc), its var values over
//! time, and the deadline misses and priority-inversion ticks rule D-20 counts (TEAM-5b of
//! `docs/spec.md`).
//!
//! Owns reading these from the interpreter's public accessors after a tick and handing them to
//! a [`TraceSink`] as [`Observation`]s. The runner observes, never the interpreter, so a single
//! robot's program trace (and the firmware's, F-2) is unchanged; nothing is kept or built unless
//! the sink [`TraceSink::observes`].

use crate::interp::Interp;
use crate::trace::{BehaviorRef, TraceSink};
use mindart_lang::ir::{Module, Value};

/// One robot's program after a tick: its state, and the behavior that holds the robot (it ran
/// last and was not paused since, D-6/D-7) with that behavior's pc, if one is started.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProgramPoint {
    pub state: u32,
    pub behavior: Option<u32>,
    pub pc: Option<u32>,
}

/// What the runner saw of the programs (TEAM-5b), as the sink receives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Observation<'a> {
    /// Every robot's [`ProgramPoint`] after a tick's programs ran, by robot index.
    Programs(&'a [ProgramPoint]),
    /// `robot`'s vars whose value differs from the last observation (every var at the start),
    /// as `(var index, value)`; a stack var gives its length.
    Vars {
        robot: u32,
        changed: &'a [(usize, Value)],
    },
    /// D-20: `b` started later than its `deadline` in this tick.
    DeadlineMiss { robot: u32, b: BehaviorRef },
    /// D-20: `b` wanted the robot this tick while a lower base-priority behavior ran.
    Inversion { robot: u32, b: BehaviorRef },
}

/// The last observed values per robot, to report only changes. Sized for a team once.
#[derive(Clone, Debug)]
pub struct ProgramObserver {
    nvars: usize,
    nbeh: usize,
    /// `vars[r * nvars + v]`: robot r's var v as last reported.
    vars: Vec<Value>,
    /// `counts[r * nbeh + b]`: robot r's (deadline misses, blocked ms) of flat behavior b.
    counts: Vec<(u64, u64)>,
    changed: Vec<(usize, Value)>,
    points: Vec<ProgramPoint>,
}

/// Value equality that takes a NaN for itself, so a NaN var is reported once, not every tick.
fn same(a: &Value, b: &Value) -> bool {
    match (*a, *b) {
        (Value::Num(x), Value::Num(y)) => x.to_bits() == y.to_bits(),
        (Value::Pos(x, y), Value::Pos(u, v)) => {
            [x, y].map(f32::to_bits) == [u, v].map(f32::to_bits)
        }
        (Value::Pose(x, y, h), Value::Pose(u, v, w)) => {
            [x, y, h].map(f32::to_bits) == [u, v, w].map(f32::to_bits)
        }
        _ => a == b,
    }
}

impl ProgramObserver {
    pub fn new(module: &Module, robots: usize) -> ProgramObserver {
        let nbeh = module.states.iter().map(|s| s.behaviors.len()).sum();
        ProgramObserver {
            nvars: module.vars.len(),
            nbeh,
            vars: vec![Value::Unit; robots * module.vars.len()],
            counts: vec![(0, 0); robots * nbeh],
            changed: Vec::new(),
            points: Vec::with_capacity(robots),
        }
    }

    /// Every var of `robot` as it starts (before its first tick).
    pub fn start(&mut self, t_ms: u32, robot: usize, p: &Interp<'_>, sink: &mut impl TraceSink) {
        self.report_vars(t_ms, robot, p, sink, true);
    }

    /// After `robot`'s program ticked at `t_ms`: its changed vars, deadline misses and
    /// priority-inversion blocking of this tick.
    pub fn after_tick(
        &mut self,
        t_ms: u32,
        robot: usize,
        p: &Interp<'_>,
        sink: &mut impl TraceSink,
    ) {
        self.report_vars(t_ms, robot, p, sink, false);
        let base = robot * self.nbeh;
        for (i, s) in p.stats().iter().enumerate() {
            let Some(last) = self.counts.get_mut(base + i) else {
                break;
            };
            let b = (s.state, s.behavior);
            if s.deadline_misses > last.0 {
                sink.observe(
                    t_ms,
                    Observation::DeadlineMiss {
                        robot: robot as u32,
                        b,
                    },
                );
            }
            if s.blocked_ms > last.1 {
                sink.observe(
                    t_ms,
                    Observation::Inversion {
                        robot: robot as u32,
                        b,
                    },
                );
            }
            *last = (s.deadline_misses, s.blocked_ms);
        }
    }

    /// Every robot's [`ProgramPoint`] after the tick at `t_ms`.
    pub fn programs<'a, 'm: 'a>(
        &mut self,
        t_ms: u32,
        programs: impl Iterator<Item = &'a Interp<'m>>,
        sink: &mut impl TraceSink,
    ) {
        self.points.clear();
        self.points.extend(programs.map(point));
        sink.observe(t_ms, Observation::Programs(&self.points));
    }

    fn report_vars(
        &mut self,
        t_ms: u32,
        robot: usize,
        p: &Interp<'_>,
        sink: &mut impl TraceSink,
        all: bool,
    ) {
        self.changed.clear();
        let base = robot * self.nvars;
        for v in 0..self.nvars {
            let (Some(now), Some(last)) = (p.var(v), self.vars.get_mut(base + v)) else {
                continue;
            };
            if all || !same(&now, last) {
                *last = now;
                self.changed.push((v, now));
            }
        }
        if !self.changed.is_empty() {
            sink.observe(
                t_ms,
                Observation::Vars {
                    robot: robot as u32,
                    changed: &self.changed,
                },
            );
        }
    }
}

/// Where one program is: its state, the behavior holding the robot and that behavior's pc.
pub fn point(p: &Interp<'_>) -> ProgramPoint {
    let behavior = p.current();
    let pc = behavior.and_then(|b| p.activation(b)).map(|a| a.pc as u32);
    ProgramPoint {
        state: p.state() as u32,
        behavior: behavior.map(|b| b as u32),
        pc,
    }
}

#[cfg(test)]
mod tests {
    use super::same;
    use mindart_lang::ir::Value;

    /// TEAM-5b: a var is reported when its value changes, and a NaN only once.
    #[test]
    fn team5b_changes_are_value_changes() {
        assert!(!same(&Value::Int(0), &Value::Int(14)));
        assert!(same(&Value::Int(3), &Value::Int(3)));
        assert!(!same(&Value::Int(0), &Value::Bool(false)));
        assert!(same(&Value::Num(f32::NAN), &Value::Num(f32::NAN)));
        assert!(!same(&Value::Num(0.0), &Value::Num(-0.0)));
        assert!(!same(&Value::Pos(1.0, 2.0), &Value::Pos(1.0, 2.5)));
        assert!(same(&Value::None, &Value::None));
    }
}
