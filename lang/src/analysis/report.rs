//! Views of an [`Analysis`] for people and tools: the `check --report` table, its JSON form,
//! and Graphviz graphs (the state machine, the lock-order graph, the resource-use graph).
//!
//! Knows the IR and the analysis facts; computes nothing new.

use super::hazards::{dev_name, equation};
use super::Analysis;
use crate::ir::{Bound, Instr, Module};
use petgraph::dot::{Config, Dot};
use petgraph::graph::DiGraph;
use serde_json::json;
use std::fmt::Write;

fn names(module: &Module, ds: &[usize]) -> String {
    if ds.is_empty() {
        "-".into()
    } else {
        ds.iter()
            .map(|&d| dev_name(module, d))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

pub fn text(a: &Analysis, module: &Module) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "program {} on {}", module.name, module.platform.name);
    let _ = writeln!(s, "resources:");
    for r in &module.resources {
        let _ = writeln!(
            s,
            "  {:<12} {}",
            dev_name(module, r.device),
            r.protocol.as_str()
        );
    }
    for (sid, st) in a.states.iter().enumerate() {
        let initial = module.states.get(sid).is_some_and(|x| x.initial);
        let _ = writeln!(
            s,
            "\nstate {}{}",
            st.name,
            if initial { " (initial)" } else { "" }
        );
        let ceil: Vec<String> = st
            .ceilings
            .iter()
            .enumerate()
            .filter_map(|(d, c)| c.map(|c| format!("{}={c}", dev_name(module, d))))
            .collect();
        let _ = writeln!(
            s,
            "  ceilings: {}",
            if ceil.is_empty() {
                "-".into()
            } else {
                ceil.join(", ")
            }
        );
        let mut order: Vec<usize> = (0..st.behaviors.len()).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(st.behaviors[i].base_priority));
        for i in order {
            let b = &st.behaviors[i];
            let dl = b
                .deadline_ms
                .map_or("-".to_string(), |d| Bound::Ms(u64::from(d)).to_string());
            let slack = b.slack_ms.map_or("-".to_string(), |x| format!("{x}ms"));
            let _ = writeln!(
                s,
                "  {:<18} prio {} eff {}  locks {}  uses {}  B {}  deadline {}  slack {}",
                b.name,
                b.base_priority,
                b.effective_priority,
                names(module, &b.locks),
                names(module, &b.uses),
                b.blocking,
                dl,
                slack
            );
            if let Some(state) = module.states.get(sid) {
                if !b.blocking_chain.is_empty() {
                    let _ = writeln!(
                        s,
                        "    {}",
                        equation(module, state, &b.name, b.blocking, &b.blocking_chain)
                    );
                }
            }
        }
    }
    let (e, w) = crate::diag::counts(&a.diagnostics);
    let _ = writeln!(s, "\n{e} error(s), {w} warning(s)");
    s
}

pub fn json(a: &Analysis, module: &Module) -> serde_json::Value {
    let resources: Vec<_> = module
        .resources
        .iter()
        .map(|r| json!({"device": dev_name(module, r.device), "protocol": r.protocol.as_str()}))
        .collect();
    let states: Vec<_> = a
        .states
        .iter()
        .map(|st| {
            let ceilings: serde_json::Map<String, serde_json::Value> = st
                .ceilings
                .iter()
                .enumerate()
                .map(|(d, c)| (dev_name(module, d).to_string(), json!(c)))
                .collect();
            let behaviors: Vec<_> = st
                .behaviors
                .iter()
                .map(|b| {
                    let chain: Vec<_> = b
                        .blocking_chain
                        .iter()
                        .map(|t| {
                            json!({
                                "behavior": t.behavior_name,
                                "what": t.what,
                                "duration": t.duration,
                            })
                        })
                        .collect();
                    json!({
                        "name": b.name,
                        "base_priority": b.base_priority,
                        "effective_priority": b.effective_priority,
                        "locks": b.locks.iter().map(|&d| dev_name(module, d)).collect::<Vec<_>>(),
                        "uses": b.uses.iter().map(|&d| dev_name(module, d)).collect::<Vec<_>>(),
                        "blocking": b.blocking,
                        "blocking_chain": chain,
                        "deadline_ms": b.deadline_ms,
                        "slack_ms": b.slack_ms,
                    })
                })
                .collect();
            json!({"name": st.name, "ceilings": ceilings, "behaviors": behaviors})
        })
        .collect();
    let codes: Vec<&str> = a.diagnostics.iter().map(|d| d.code).collect();
    json!({
        "program": module.name,
        "platform": module.platform.name,
        "resources": resources,
        "states": states,
        "diagnostics": codes,
    })
}

/// Which graph [`dot`] draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GraphKind {
    /// States and their `goto` edges (labelled with the behavior that switches).
    Fsm,
    /// The lock-order graph: device → device when a behavior takes the second holding the first.
    Locks,
    /// Behaviors → devices they use (`uses`) or lock (`lock`).
    Resources,
}

/// Graphviz text of one view of the module.
pub fn dot(module: &Module, what: GraphKind) -> String {
    let mut g: DiGraph<String, String> = DiGraph::new();
    match what {
        GraphKind::Fsm => {
            let nodes: Vec<_> = module
                .states
                .iter()
                .map(|s| {
                    g.add_node(if s.initial {
                        format!("{} (initial)", s.name)
                    } else {
                        s.name.clone()
                    })
                })
                .collect();
            for (sid, s) in module.states.iter().enumerate() {
                for b in &s.behaviors {
                    let mut targets: Vec<usize> = b
                        .code
                        .iter()
                        .filter_map(|i| match i {
                            Instr::Goto { state } => Some(*state),
                            _ => None,
                        })
                        .collect();
                    targets.sort_unstable();
                    targets.dedup();
                    for t in targets {
                        if let Some(&to) = nodes.get(t) {
                            g.add_edge(nodes[sid], to, b.name.clone());
                        }
                    }
                }
            }
        }
        GraphKind::Locks => {
            let nodes: Vec<_> = module
                .platform
                .devices
                .iter()
                .map(|d| g.add_node(d.name.clone()))
                .collect();
            for s in &module.states {
                for b in &s.behaviors {
                    for sec in &b.sections {
                        for &o in &sec.outer {
                            for &r in &sec.resources {
                                if let (Some(&a), Some(&c)) = (nodes.get(o), nodes.get(r)) {
                                    g.add_edge(a, c, format!("{}.{}", s.name, b.name));
                                }
                            }
                        }
                    }
                }
            }
        }
        GraphKind::Resources => {
            let devs: Vec<_> = module
                .platform
                .devices
                .iter()
                .map(|d| g.add_node(d.name.clone()))
                .collect();
            for s in &module.states {
                for b in &s.behaviors {
                    let n = g.add_node(format!("{}.{} ({})", s.name, b.name, b.priority));
                    for &d in &b.devices_used {
                        if let Some(&t) = devs.get(d) {
                            g.add_edge(n, t, "uses".into());
                        }
                    }
                    for &d in &b.devices_locked {
                        if let Some(&t) = devs.get(d) {
                            g.add_edge(n, t, "lock".into());
                        }
                    }
                }
            }
        }
    }
    format!("{}", Dot::with_config(&g, &[Config::EdgeNoLabel][..0]))
}

/// The blocking equation of one behavior, `B(H) = 5s (localize in L, atomic) = 5s`, as the
/// report and E0302's note write it (for the language server's hover).
pub fn blocking_equation(
    module: &Module,
    state: usize,
    name: &str,
    total: Bound,
    chain: &[super::BlockingTerm],
) -> Option<String> {
    let st = module.states.get(state)?;
    Some(equation(module, st, name, total, chain))
}
