//! Hazard analysis over the IR: ceilings and effective priorities, worst-case blocking, and the
//! hazards E0301-E0306 and lints W0410+. Reads only [`crate::ir`]; produces plain data
//! ([`Analysis`]) that `check --report`, the interpreter's soundness tests and the emitter read.
//!
//! Owns rules H-n of `docs/spec.md`. Must not know the AST, the checker's tables, the
//! interpreter or the simulator: everything it needs is in the [`Module`].
//!
//! Sub-modules: [`blocking`] (ceilings, effective priorities, B(H)), [`hazards`] (E0301-E0306),
//! [`lints`] (W0410-W0414), [`report`] (text, JSON and Graphviz views), `gen` (a program
//! generator for property tests, hidden from the docs).

pub mod blocking;
#[cfg(any(test, feature = "testing"))]
#[doc(hidden)]
pub mod gen;
pub mod hazards;
pub mod lints;
pub mod report;

use crate::diag::Diagnostic;
use crate::ir::{BehaviorId, Bound, DeviceId, Module, OpId, Pc};
use crate::source::Span;
use serde::Serialize;

pub use report::{dot, GraphKind};

/// Everything `check` proves about a module.
#[derive(Clone, Debug, Serialize)]
pub struct Analysis {
    /// One entry per state, in state order.
    pub states: Vec<StateFacts>,
    /// Hazards (errors) and lints (warnings), sorted by position.
    #[serde(skip)]
    pub diagnostics: Vec<Diagnostic>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StateFacts {
    pub name: String,
    /// Per device: ceiling(R) in this state (rule H-ceiling).
    pub ceilings: Vec<Option<u32>>,
    /// In source order, like [`crate::ir::StateIr::behaviors`].
    pub behaviors: Vec<BehaviorFacts>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BehaviorFacts {
    pub name: String,
    pub base_priority: u32,
    /// The highest priority it can run at through ceilings and inheritance (rule H-eff).
    /// An atomic op additionally keeps its behavior the winner until the op ends.
    pub effective_priority: u32,
    pub locks: Vec<DeviceId>,
    pub uses: Vec<DeviceId>,
    /// B(H): worst-case time, per activation, this behavior is ready but kept from running by
    /// lower-priority work (rule H-block).
    pub blocking: Bound,
    /// The terms that add up to `blocking`.
    pub blocking_chain: Vec<BlockingTerm>,
    /// The part of B(H) that can fall between H becoming ready and H starting (rule
    /// H-block-start): what a `deadline` (max time from trigger to start) is checked against.
    /// Equal to `blocking` unless H can later wait on an `inherit` or `none` lock.
    pub start_blocking: Bound,
    pub start_chain: Vec<BlockingTerm>,
    /// Lower holders a middle behavior can starve while this one waits on them (rule
    /// H-inversion): each makes B(H) unbounded and is an E0301.
    #[serde(skip)]
    pub inversions: Vec<Inversion>,
    pub deadline_ms: Option<u32>,
    /// `deadline - start_blocking` when both are bounded (negative: E0302).
    pub slack_ms: Option<i64>,
}

/// One contribution to a blocking bound: lower-priority behavior `behavior` runs for at most
/// `duration` while the blocked behavior waits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BlockingTerm {
    /// Index of the lower-priority behavior in its state.
    pub behavior: BehaviorId,
    pub behavior_name: String,
    pub what: BlockingWhat,
    pub duration: Bound,
    /// Where the term comes from (the atomic call, the `lock`), for labels.
    pub span: Span,
}

/// A preemptible section `section` of lower-priority `holder` that the blocked behavior can
/// wait on through `resource`, while `preempter` (between the holder's floor and the waiter)
/// can run for as long as it likes: an unbounded priority inversion (E0301).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Inversion {
    pub holder: BehaviorId,
    /// Index into the holder's sections.
    pub section: usize,
    pub preempter: BehaviorId,
    pub resource: DeviceId,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum BlockingWhat {
    /// A run of atomic op calls (with no other yield point between them) starting at `pc`.
    AtomicRun { op: OpId, pc: Pc },
    /// The critical section whose `Lock` is at `start`.
    Section { resources: Vec<DeviceId>, start: Pc },
    /// Under protocol `none`, behavior `preempter` (between the holder and the blocked
    /// behavior) can run for an unbounded time while the holder keeps the section at `start`.
    Preempted {
        resources: Vec<DeviceId>,
        start: Pc,
        preempter: BehaviorId,
    },
}

impl Analysis {
    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.is_error())
    }
    pub fn has_errors(&self) -> bool {
        self.errors().next().is_some()
    }
    /// The facts of behavior `b` of state `s`.
    pub fn behavior(&self, s: usize, b: usize) -> Option<&BehaviorFacts> {
        self.states.get(s).and_then(|st| st.behaviors.get(b))
    }
    pub fn report_text(&self, module: &Module) -> String {
        report::text(self, module)
    }
    pub fn report_json(&self, module: &Module) -> serde_json::Value {
        report::json(self, module)
    }
}

/// Run every analysis over a module. Never panics on a well-formed module (one whose indices
/// are in range, as lowering produces); out-of-range indices are skipped, not trusted.
pub fn analyze(module: &Module) -> Analysis {
    let mut states = Vec::with_capacity(module.states.len());
    let mut diagnostics = Vec::new();
    for (sid, state) in module.states.iter().enumerate() {
        let facts = blocking::state_facts(module, sid);
        diagnostics.extend(hazards::state_hazards(module, sid, &facts));
        let _ = state;
        states.push(facts);
    }
    diagnostics.extend(lints::lints(module));
    crate::diag::sort(&mut diagnostics);
    Analysis {
        states,
        diagnostics,
    }
}
