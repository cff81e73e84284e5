//! The hazards of DESIGN §5, per state: E0301 unbounded priority inversion, E0302 blocking
//! past a deadline, E0303 re-entrancy, E0304 deadlock, E0305 device race, E0306 re-entrant
//! lock (rules H-inversion ... H-relock in `docs/spec.md`).
//!
//! Knows the IR and the facts of [`super::blocking`]; must not know the AST or the runtime.
//! Every diagnostic names the parties in the paper's words and points at the statements.

use super::blocking::{devices_at, held_floor, is_preemption_point, preemptible, protocol};
use super::{BlockingTerm, BlockingWhat, StateFacts};
use crate::diag::Diagnostic;
use crate::ir::{BehaviorIr, Bound, DeviceId, Module, Pc, StateIr};
use crate::source::Span;
use crate::syntax::ast::Protocol;
use petgraph::graph::{DiGraph, NodeIndex};

pub(crate) fn dev_name(module: &Module, d: DeviceId) -> &str {
    module
        .platform
        .devices
        .get(d)
        .map(|x| x.name.as_str())
        .unwrap_or("?")
}

fn dev_list(module: &Module, ds: &[DeviceId]) -> String {
    ds.iter()
        .map(|&d| dev_name(module, d))
        .collect::<Vec<_>>()
        .join(", ")
}

fn span_at(b: &BehaviorIr, pc: Pc) -> Span {
    b.spans.get(pc).copied().unwrap_or(b.span)
}

/// All hazards of state `sid`.
pub fn state_hazards(module: &Module, sid: usize, facts: &StateFacts) -> Vec<Diagnostic> {
    let Some(state) = module.states.get(sid) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    inversion(module, state, facts, &mut out);
    deadlines(module, state, facts, &mut out);
    reentrancy(module, state, &mut out);
    deadlock(module, state, &mut out);
    races(module, state, &mut out);
    relock(module, state, &mut out);
    out
}

/// E0301 (rule H-inversion): R under `none`; L < M < H; L and H lock R; M does not; L's
/// section on R is preemptible. One diagnostic per (H, R), naming the closest such L and the
/// highest such M.
///
/// Also, for every inversion the blocking bound found (`BehaviorFacts::inversions`: a lower
/// holder H can wait on, directly, through a nested lock or through a chain, that a middle
/// behavior can starve, whether or not the middle behavior locks the resource on some path)
/// and that the rule above did not already report for (H, the holder's section): E0301, so
/// an unbounded B(H) from a preempted holder never goes unreported.
fn inversion(module: &Module, state: &StateIr, facts: &StateFacts, out: &mut Vec<Diagnostic>) {
    let bs = &state.behaviors;
    let mut by_prio: Vec<usize> = (0..bs.len()).collect();
    by_prio.sort_by_key(|&i| std::cmp::Reverse(bs[i].priority));
    let ceil = state.ceilings.clone();
    let mut reported: Vec<(usize, usize, Pc)> = Vec::new();
    for r in 0..module.platform.devices.len() {
        if protocol(module, r) != Protocol::None {
            continue;
        }
        for &h in &by_prio {
            let hb = &bs[h];
            if !hb.devices_locked.contains(&r) {
                continue;
            }
            let found = by_prio.iter().find_map(|&l| {
                let lb = &bs[l];
                if lb.priority >= hb.priority || !lb.devices_locked.contains(&r) {
                    return None;
                }
                lb.sections
                    .iter()
                    .filter(|s| s.resources.contains(&r) && preemptible(module, lb, s))
                    .find_map(|sec| {
                        // Ceiling resources held with R keep L above anything up to them.
                        let floor = held_floor(module, &ceil, lb, sec);
                        let m = by_prio.iter().copied().find(|&m| {
                            bs[m].priority < hb.priority
                                && bs[m].priority > floor
                                && !bs[m].devices_locked.contains(&r)
                        })?;
                        Some((l, sec, m))
                    })
            });
            let Some((l, lsec, m)) = found else { continue };
            if reported.contains(&(h, l, lsec.start)) {
                continue;
            }
            reported.push((h, l, lsec.start));
            let rn = dev_name(module, r);
            let hspan = hb
                .sections
                .iter()
                .find(|s| s.resources.contains(&r))
                .map_or(hb.name_span, |s| s.span);
            let (ln, mn, hn) = (&bs[l].name, &bs[m].name, &hb.name);
            out.push(
                Diagnostic::error(
                    "E0301",
                    format!("unbounded priority inversion: {hn} can wait on `{rn}` for as long as {mn} runs"),
                    hspan,
                    format!("{hn} (priority {}) locks `{rn}` here", hb.priority),
                )
                .with_label(lsec.span, format!("held here by lower-priority {ln} (priority {}), which can be preempted inside", bs[l].priority))
                .with_label(bs[m].name_span, format!("{mn} (priority {}) preempts {ln} while {hn} waits", bs[m].priority))
                .with_note(format!("`{rn}` has protocol `none`: {ln} keeps its base priority while it holds `{rn}`"))
                .with_help(format!("declare `resource {rn}: ceiling` (or `inherit`)")),
            );
        }
    }
    for &h in &by_prio {
        let (Some(hb), Some(hf)) = (bs.get(h), facts.behaviors.get(h)) else {
            continue;
        };
        // One per (H, resource): the holder at the lowest floor, the one a middle behavior
        // starves first (the others on a chain wait on it).
        let mut invs: Vec<(u32, &super::Inversion)> = hf
            .inversions
            .iter()
            .filter_map(|inv| {
                let lb = bs.get(inv.holder)?;
                let sec = lb.sections.get(inv.section)?;
                Some((held_floor(module, &ceil, lb, sec), inv))
            })
            .collect();
        invs.sort_by_key(|(f, inv)| (inv.resource, *f, inv.holder, inv.section));
        let mut done: Vec<DeviceId> = Vec::new();
        for (floor, inv) in invs {
            let (Some(lb), Some(mb)) = (bs.get(inv.holder), bs.get(inv.preempter)) else {
                continue;
            };
            let Some(lsec) = lb.sections.get(inv.section) else {
                continue;
            };
            let r = inv.resource;
            if done.contains(&r) {
                continue;
            }
            done.push(r);
            if reported.contains(&(h, inv.holder, lsec.start)) {
                continue;
            }
            reported.push((h, inv.holder, lsec.start));
            let rn = dev_name(module, r);
            let (ln, mn, hn) = (&lb.name, &mb.name, &hb.name);
            let p = match protocol(module, r) {
                Protocol::None => "none",
                Protocol::Inherit => "inherit",
                Protocol::Ceiling => "ceiling",
            };
            out.push(
                Diagnostic::error(
                    "E0301",
                    format!("unbounded priority inversion: {hn} can wait on `{rn}` for as long as {mn} runs"),
                    hb.name_span,
                    format!("{hn} (priority {}) can wait, directly or through the locks it waits on, for `{rn}`", hb.priority),
                )
                .with_label(lsec.span, format!("held here by lower-priority {ln} (priority {}), which can be preempted inside", lb.priority))
                .with_label(mb.name_span, format!("{mn} (priority {}) preempts {ln} while {hn} waits", mb.priority))
                .with_note(format!("`{rn}` has protocol `{p}`: {ln} runs at priority {floor} while it holds `{rn}`, below {mn}"))
                .with_help(format!("declare `resource {rn}: inherit` (or a `ceiling` at least {hn}'s)")),
            );
        }
    }
}

fn describe(module: &Module, state: &StateIr, t: &BlockingTerm) -> String {
    match &t.what {
        BlockingWhat::AtomicRun { op, .. } => {
            let name = module
                .platform
                .ops
                .get(*op)
                .map_or("?", |o| o.name.as_str());
            format!("{} ({name} in {}, atomic)", t.duration, t.behavior_name)
        }
        BlockingWhat::Section { resources, .. } => format!(
            "{} (section on {} in {})",
            t.duration,
            dev_list(module, resources),
            t.behavior_name
        ),
        BlockingWhat::Preempted {
            resources,
            preempter,
            ..
        } => format!(
            "{} (section on {} in {}, preempted by {})",
            t.duration,
            dev_list(module, resources),
            t.behavior_name,
            state
                .behaviors
                .get(*preempter)
                .map_or("?", |b| b.name.as_str())
        ),
    }
}

/// The blocking equation as a note: `B(H) = 5s (localize in L, atomic) + 0ms = 5s`.
pub(crate) fn equation(
    module: &Module,
    state: &StateIr,
    name: &str,
    total: Bound,
    chain: &[BlockingTerm],
) -> String {
    let terms = if chain.is_empty() {
        "0ms".to_string()
    } else {
        chain
            .iter()
            .map(|t| describe(module, state, t))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    format!("B({name}) = {terms} = {total}")
}

/// E0302 (rule H-deadline): B(H) > deadline.
fn deadlines(module: &Module, state: &StateIr, facts: &StateFacts, out: &mut Vec<Diagnostic>) {
    for (h, b) in state.behaviors.iter().enumerate() {
        let (Some(dl), Some(f)) = (b.deadline_ms, facts.behaviors.get(h)) else {
            continue;
        };
        let dlb = Bound::Ms(u64::from(dl));
        if f.start_blocking <= dlb {
            continue;
        }
        let span = b.deadline_span.unwrap_or(b.name_span);
        let mut d = Diagnostic::error(
            "E0302",
            format!(
                "{} can be kept from starting by lower-priority behaviors for {}, longer than its deadline {}",
                b.name, f.start_blocking, dlb
            ),
            span,
            format!("deadline {dlb}"),
        );
        for t in &f.start_chain {
            let msg = match &t.what {
                BlockingWhat::AtomicRun { op, .. } => format!(
                    "{} runs atomic `{}` here for {}: it cannot be preempted",
                    t.behavior_name,
                    module
                        .platform
                        .ops
                        .get(*op)
                        .map_or("?", |o| o.name.as_str()),
                    t.duration
                ),
                BlockingWhat::Section { resources, .. } => format!(
                    "{} holds {} here for {}",
                    t.behavior_name,
                    dev_list(module, resources),
                    t.duration
                ),
                BlockingWhat::Preempted {
                    resources,
                    preempter,
                    ..
                } => format!(
                    "{} holds {} here and can be preempted by {} for an unbounded time",
                    t.behavior_name,
                    dev_list(module, resources),
                    state
                        .behaviors
                        .get(*preempter)
                        .map_or("?", |x| x.name.as_str())
                ),
            };
            d = d.with_label(t.span, msg);
        }
        d = d.with_note(format!(
            "{} > deadline {dlb}",
            equation(module, state, &b.name, f.start_blocking, &f.start_chain)
        ));
        let mut fixes = Vec::new();
        if let Bound::Ms(_) = f.blocking {
            fixes.push(format!(
                "give {} a deadline of at least {}",
                b.name, f.blocking
            ));
        }
        for t in &f.blocking_chain {
            let fix = match &t.what {
                BlockingWhat::AtomicRun { op, .. } => format!(
                    "make `{}` non-atomic or shorter",
                    module
                        .platform
                        .ops
                        .get(*op)
                        .map_or("?", |o| o.name.as_str())
                ),
                BlockingWhat::Section { resources, .. } => {
                    let mut s = format!(
                        "shorten the section on {} in {}",
                        dev_list(module, resources),
                        t.behavior_name
                    );
                    if resources
                        .iter()
                        .any(|&r| protocol(module, r) != Protocol::Ceiling)
                    {
                        s.push_str(" or use `ceiling`");
                    }
                    s
                }
                BlockingWhat::Preempted { resources, .. } => format!(
                    "declare {} with protocol `ceiling` (or `inherit`)",
                    resources
                        .iter()
                        .map(|&r| format!("`resource {}`", dev_name(module, r)))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            if !fixes.contains(&fix) {
                fixes.push(fix);
            }
        }
        d = d.with_help(fixes.join(", or "));
        out.push(d);
    }
}

/// Dataflow fact for E0303: whether device D has been used in this activation, and the
/// first yield point since that use at which D was not held.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Use {
    Fresh,
    Used,
    Yielded(Pc),
}

impl Use {
    fn join(self, o: Use) -> Use {
        match (self, o) {
            (Use::Yielded(a), Use::Yielded(b)) => Use::Yielded(a.min(b)),
            (Use::Yielded(a), _) | (_, Use::Yielded(a)) => Use::Yielded(a),
            (Use::Used, _) | (_, Use::Used) => Use::Used,
            _ => Use::Fresh,
        }
    }
}

/// E0303 (rule H-reentrancy): for each behavior L and stateful device D it uses and does not
/// preserve, with a higher-priority user of D in the state: a forward dataflow over L's CFG
/// finds a use of D reached after a preemption point where D is not held. A preemption point
/// that is itself a use (a non-atomic op on D) counts: the op restarts after preemption.
fn reentrancy(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    for (li, lb) in state.behaviors.iter().enumerate() {
        for &d in &lb.devices_used {
            let Some(dev) = module.platform.devices.get(d) else {
                continue;
            };
            if !dev.stateful || lb.preserves.contains(&d) {
                continue;
            }
            let Some((xi, xpc)) = state.behaviors.iter().enumerate().find_map(|(xi, xb)| {
                if xi == li || xb.priority <= lb.priority || !xb.devices_used.contains(&d) {
                    return None;
                }
                let pc = xb
                    .code
                    .iter()
                    .position(|i| devices_at(module, i).contains(&d))?;
                Some((xi, pc))
            }) else {
                continue;
            };
            let Some((use_pc, yield_pc)) = second_use(module, lb, d) else {
                continue;
            };
            let xb = &state.behaviors[xi];
            let dn = &dev.name;
            let mut diag = Diagnostic::error(
                "E0303",
                format!(
                    "re-entrancy hazard: {} uses `{dn}` again after it may have been moved by {}",
                    lb.name, xb.name
                ),
                span_at(lb, use_pc),
                format!("uses `{dn}` expecting the state it left it in"),
            );
            if yield_pc != use_pc {
                diag = diag.with_label(
                    span_at(lb, yield_pc),
                    format!("{} can be preempted here without holding `{dn}`", lb.name),
                );
            } else {
                diag = diag.with_note(format!(
                    "this op yields while it runs and restarts when {} resumes",
                    lb.name
                ));
            }
            out.push(
                diag.with_label(
                    span_at(xb, xpc),
                    format!(
                        "higher-priority {} (priority {}) uses `{dn}` meanwhile",
                        xb.name, xb.priority
                    ),
                )
                .with_help(format!(
                    "add `preserves {dn}` to {}, or hold `lock {dn}` across the yield",
                    lb.name
                )),
            );
        }
    }
}

/// The first (by pc) use of `d` reached after an unprotected preemption point, with that point.
fn second_use(module: &Module, b: &BehaviorIr, d: DeviceId) -> Option<(Pc, Pc)> {
    let n = b.code.len();
    if n == 0 {
        return None;
    }
    let mut input: Vec<Option<Use>> = vec![None; n];
    input[0] = Some(Use::Fresh);
    let mut work = vec![0usize];
    let mut found: Option<(Pc, Pc)> = None;
    while let Some(pc) = work.pop() {
        let Some(st) = input[pc] else { continue };
        let ins = &b.code[pc];
        let uses = devices_at(module, ins).contains(&d);
        let unheld = !b.held.get(pc).is_some_and(|h| h.contains(&d));
        let yields = is_preemption_point(module, ins) && unheld && st != Use::Fresh;
        if uses {
            let hit = match st {
                Use::Yielded(y) => Some(y),
                _ if yields => Some(pc),
                _ => None,
            };
            if let Some(y) = hit {
                if found.is_none_or(|(u, _)| pc < u) {
                    found = Some((pc, y));
                }
            }
        }
        let outst = if uses {
            Use::Used
        } else if yields {
            match st {
                Use::Yielded(y) => Use::Yielded(y),
                _ => Use::Yielded(pc),
            }
        } else {
            st
        };
        for s in ins.successors(pc) {
            if s >= n {
                continue;
            }
            let new = match input[s] {
                None => outst,
                Some(old) => old.join(outst),
            };
            if input[s] != Some(new) {
                input[s] = Some(new);
                work.push(s);
            }
        }
    }
    found
}

/// One lock-order edge: behavior `by` takes `inner` while holding `outer`.
struct Edge {
    by: usize,
    span: Span,
}

/// E0304 (rule H-deadlock): a cycle in the lock-order graph of the state that involves a
/// resource under `none` or `inherit` and whose edges can be taken by distinct behaviors
/// (one behavior holds one nest of locks at a time).
fn deadlock(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    let nd = module.platform.devices.len();
    let mut g: DiGraph<DeviceId, Vec<Edge>> = DiGraph::new();
    let nodes: Vec<NodeIndex> = (0..nd).map(|d| g.add_node(d)).collect();
    for (bi, b) in state.behaviors.iter().enumerate() {
        for s in &b.sections {
            for &o in &s.outer {
                for &r in &s.resources {
                    if o == r || o >= nd || r >= nd {
                        continue;
                    }
                    let e = match g.find_edge(nodes[o], nodes[r]) {
                        Some(e) => e,
                        None => g.add_edge(nodes[o], nodes[r], Vec::new()),
                    };
                    if let Some(w) = g.edge_weight_mut(e) {
                        if !w.iter().any(|x| x.by == bi) {
                            w.push(Edge {
                                by: bi,
                                span: s.span,
                            });
                        }
                    }
                }
            }
        }
    }
    for scc in petgraph::algo::tarjan_scc(&g) {
        if scc.len() < 2 {
            continue;
        }
        if scc
            .iter()
            .all(|&n| protocol(module, g[n]) == Protocol::Ceiling)
        {
            continue;
        }
        let Some(cycle) = find_cycle(&g, &scc) else {
            continue;
        };
        // cycle: (from, to, behavior, span)
        let desc = cycle
            .iter()
            .map(|(a, b, by, _)| {
                format!(
                    "{} → {} in {}",
                    dev_name(module, *a),
                    dev_name(module, *b),
                    state.behaviors[*by].name
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let (a0, b0, by0, sp0) = &cycle[0];
        let mut d = Diagnostic::error(
            "E0304",
            format!("deadlock: locks taken in a cycle ({desc})"),
            *sp0,
            format!(
                "{} takes `{}` while holding `{}`",
                state.behaviors[*by0].name,
                dev_name(module, *b0),
                dev_name(module, *a0)
            ),
        );
        for (a, b, by, sp) in cycle.iter().skip(1) {
            d = d.with_label(
                *sp,
                format!(
                    "{} takes `{}` while holding `{}`",
                    state.behaviors[*by].name,
                    dev_name(module, *b),
                    dev_name(module, *a)
                ),
            );
        }
        let names: Vec<&str> = cycle.iter().map(|(a, ..)| dev_name(module, *a)).collect();
        out.push(
            d.with_note(format!("lock order: {desc}"))
                .with_help(format!(
            "take the locks in one order, or lock them at once: `lock {}`, or use `ceiling`",
            names.join(", ")
        )),
        );
    }
}

type CycleEdge = (DeviceId, DeviceId, usize, Span);

/// A simple cycle inside `scc` whose edges are taken by pairwise distinct behaviors. The
/// search is bounded (device counts are small; the bound keeps a hostile input cheap).
fn find_cycle(g: &DiGraph<DeviceId, Vec<Edge>>, scc: &[NodeIndex]) -> Option<Vec<CycleEdge>> {
    let mut budget = 20_000usize;
    let mut starts = scc.to_vec();
    starts.sort();
    for &start in &starts {
        let mut path: Vec<CycleEdge> = Vec::new();
        let mut visited = vec![start];
        if dfs(g, scc, start, start, &mut path, &mut visited, &mut budget) {
            return Some(path);
        }
    }
    None
}

fn dfs(
    g: &DiGraph<DeviceId, Vec<Edge>>,
    scc: &[NodeIndex],
    start: NodeIndex,
    at: NodeIndex,
    path: &mut Vec<CycleEdge>,
    visited: &mut Vec<NodeIndex>,
    budget: &mut usize,
) -> bool {
    let mut nexts: Vec<_> = g.edges(at).collect();
    nexts.sort_by_key(petgraph::visit::EdgeRef::target);
    for e in nexts {
        use petgraph::visit::EdgeRef;
        let to = e.target();
        if !scc.contains(&to) {
            continue;
        }
        for edge in e.weight() {
            if *budget == 0 {
                return false;
            }
            *budget -= 1;
            if path.iter().any(|p| p.2 == edge.by) {
                continue;
            }
            path.push((g[at], g[to], edge.by, edge.span));
            if to == start {
                return true;
            }
            if !visited.contains(&to) {
                visited.push(to);
                if dfs(g, scc, start, to, path, visited, budget) {
                    return true;
                }
                visited.pop();
            }
            path.pop();
        }
    }
    false
}

/// E0305 (rule H-race): a device used (through ops) by two or more behaviors of the state,
/// used by one of them where it is not held.
fn races(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    for d in 0..module.platform.devices.len() {
        let users: Vec<usize> = (0..state.behaviors.len())
            .filter(|&i| state.behaviors[i].devices_used.contains(&d))
            .collect();
        if users.len() < 2 {
            continue;
        }
        let dn = dev_name(module, d);
        for &u in &users {
            let b = &state.behaviors[u];
            let Some(pc) = b.code.iter().enumerate().position(|(pc, i)| {
                devices_at(module, i).contains(&d)
                    && !b.held.get(pc).is_some_and(|h| h.contains(&d))
            }) else {
                continue;
            };
            let others: Vec<&str> = users
                .iter()
                .filter(|&&o| o != u)
                .map(|&o| state.behaviors[o].name.as_str())
                .collect();
            let mut diag = Diagnostic::error(
                "E0305",
                format!(
                    "device race: {} uses `{dn}` without holding its lock",
                    b.name
                ),
                span_at(b, pc),
                format!("uses `{dn}` outside a `lock {dn}`"),
            );
            for &o in users.iter().filter(|&&o| o != u) {
                let ob = &state.behaviors[o];
                if let Some(opc) = ob
                    .code
                    .iter()
                    .position(|i| devices_at(module, i).contains(&d))
                {
                    diag =
                        diag.with_label(span_at(ob, opc), format!("{} also uses `{dn}`", ob.name));
                }
            }
            out.push(
                diag.with_note(format!(
                    "`{dn}` is shared by {} and {}",
                    b.name,
                    others.join(", ")
                ))
                .with_help(format!("wrap the use in `lock {dn} {{ ... }}`")),
            );
        }
    }
}

/// E0306 (rule H-relock): a `lock` of a resource already held.
fn relock(module: &Module, state: &StateIr, out: &mut Vec<Diagnostic>) {
    for b in &state.behaviors {
        for s in &b.sections {
            let mut seen: Vec<DeviceId> = Vec::new();
            for &r in &s.resources {
                let again = s.outer.contains(&r) || seen.contains(&r);
                seen.push(r);
                if !again {
                    continue;
                }
                let rn = dev_name(module, r);
                let mut d = Diagnostic::error(
                    "E0306",
                    format!(
                        "re-entrant lock: {} locks `{rn}` while it already holds it",
                        b.name
                    ),
                    s.span,
                    format!("`{rn}` is already held here"),
                );
                if let Some(o) = b
                    .sections
                    .iter()
                    .find(|o| o.start < s.start && o.end > s.end && o.resources.contains(&r))
                {
                    d = d.with_label(o.span, format!("`{rn}` first locked here"));
                }
                out.push(d.with_help(format!(
                    "remove the inner `lock {rn}`: the outer one already protects this code"
                )));
            }
        }
    }
}
