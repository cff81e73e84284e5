//! A generator of well-typed MBL programs, as source text, for property tests: this crate's
//! (`tests/analysis_props.rs`) and the runtime's soundness tests. Hidden from the docs: a test
//! helper, not an API. Deterministic: a tiny xorshift, so it needs no dependency.
//!
//! Each program declares its own platform (sensors, one actuator, devices, timed and atomic
//! ops) and a program with random protocols, states, prioritized behaviors, nested locks,
//! waits, `for` commands, `repeat`, `if`, `goto`, deadlines and `preserves`. It never
//! generates `loop` or `wait until` outside what the checker accepts, nor `goto` inside a
//! `lock`. [`Variant`] renders the same program renamed, reordered or with a changed
//! protocol, deadline or `preserves`, for metamorphic properties.

use std::fmt::Write;

/// xorshift64*: small, fast, good enough for test generation.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `0..n` (0 when `n == 0`).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }
    pub fn chance(&mut self, percent: u64) -> bool {
        self.next_u64() % 100 < percent
    }
}

#[derive(Clone, Debug)]
enum Stmt {
    Drive(u32),
    Wait(u32),
    Op(usize),
    Lock(Vec<usize>, Vec<Stmt>),
    If(usize, Vec<Stmt>, Vec<Stmt>),
    Repeat(u32, Vec<Stmt>),
    Goto(usize),
}

#[derive(Clone, Debug)]
enum Trig {
    When(usize),
    Always,
    Every(u32),
}

#[derive(Clone, Debug)]
struct Beh {
    prio: u32,
    trig: Trig,
    deadline: Option<u32>,
    preserves: Vec<usize>,
    body: Vec<Stmt>,
}

#[derive(Clone, Debug)]
struct Op {
    uses: Vec<usize>,
    takes: u32,
    atomic: bool,
}

/// The abstract program [`render`] prints.
#[derive(Clone, Debug)]
struct Prog {
    sensors: usize,
    stateful: Vec<bool>,
    ops: Vec<Op>,
    /// 0 none, 1 inherit, 2 ceiling; per device.
    protocols: Vec<u8>,
    states: Vec<Vec<Beh>>,
    /// The `restore` time of every stateful device (0: none written).
    restore_ms: u32,
}

/// How to render a generated program (the identity by default).
#[derive(Clone, Debug, Default)]
pub struct Variant {
    /// Prefix of every identifier: a renaming (a bijection) for any non-empty value.
    pub prefix: String,
    /// Reverse the order of declarations (platform members, resources, states, behaviors).
    pub reorder: bool,
    /// Every resource under `ceiling`.
    pub all_ceiling: bool,
    /// Every behavior `preserves` every stateful device it may use.
    pub add_preserves: bool,
    /// Added to every deadline.
    pub deadline_extra_ms: u32,
    /// Stateful devices without a `restore` time (no D-9 restore step on resume).
    pub no_restore_cost: bool,
}

/// A well-typed program from `seed`; `size` (1..) scales the number of states, behaviors,
/// devices and statements.
pub fn generate_program(seed: u64, size: usize) -> String {
    generate_variant(seed, size, &Variant::default())
}

pub fn generate_variant(seed: u64, size: usize, v: &Variant) -> String {
    render(&build(seed, size), v)
}

fn build(seed: u64, size: usize) -> Prog {
    let mut r = Rng::new(seed);
    let size = size.max(1);
    let sensors = 1 + r.below(3);
    let devices = 1 + r.below(size.min(4) + 1);
    let stateful = (0..devices).map(|_| r.chance(50)).collect();
    let nops = 1 + r.below(devices + 2);
    let ops = (0..nops)
        .map(|_| {
            let mut uses: Vec<usize> = (0..devices).filter(|_| r.chance(40)).collect();
            if uses.is_empty() {
                uses.push(r.below(devices));
            }
            Op {
                uses,
                takes: [0, 100, 300, 1000, 5000][r.below(5)],
                atomic: r.chance(30),
            }
        })
        .collect();
    let protocols = (0..devices).map(|_| r.below(3) as u8).collect();
    let nstates = 1 + r.below(size.min(3));
    let mut p = Prog {
        sensors,
        stateful,
        ops,
        protocols,
        states: Vec::new(),
        restore_ms: 100,
    };
    for s in 0..nstates {
        let nb = 1 + r.below(size.min(4) + 1);
        let mut prios: Vec<u32> = (1..=8).collect();
        let mut behs = Vec::new();
        for _ in 0..nb {
            let prio = prios.remove(r.below(prios.len()));
            let trig = match r.below(4) {
                0 => Trig::Always,
                1 => Trig::Every(1000 * (1 + r.below(10) as u32)),
                _ => Trig::When(r.below(sensors)),
            };
            let n = 2 + r.below(size + 1);
            let mut body = gen_block(&mut r, &p, n, 0, &[]);
            if nstates > 1 && r.chance(30) {
                body.push(Stmt::Goto((s + 1 + r.below(nstates - 1)) % nstates));
            }
            let deadline = r.chance(40).then(|| [100, 500, 2000, 6000][r.below(4)]);
            let preserves = (0..devices)
                .filter(|&d| p.stateful[d] && r.chance(25))
                .collect();
            behs.push(Beh {
                prio,
                trig,
                deadline,
                preserves,
                body,
            });
        }
        p.states.push(behs);
    }
    p
}

/// `held`: the devices locked around this block. Most uses are generated under a lock of
/// their devices and most nested locks take only devices not yet held, so that a fair share
/// of programs is accepted (the runtime's soundness tests need accepted programs); the rest
/// exercise E0305 and E0306.
fn gen_block(r: &mut Rng, p: &Prog, n: usize, depth: usize, held: &[usize]) -> Vec<Stmt> {
    let mut out = Vec::new();
    for _ in 0..n {
        let s = match r.below(if depth >= 2 { 3 } else { 7 }) {
            0 => Stmt::Drive([100, 500, 1000][r.below(3)]),
            1 => Stmt::Wait([100, 200, 1000][r.below(3)]),
            2 => {
                let o = r.below(p.ops.len());
                let missing: Vec<usize> = p.ops[o]
                    .uses
                    .iter()
                    .copied()
                    .filter(|d| !held.contains(d))
                    .collect();
                if !missing.is_empty() && r.chance(85) {
                    Stmt::Lock(missing, vec![Stmt::Op(o)])
                } else {
                    Stmt::Op(o)
                }
            }
            3 | 4 => {
                let devs = p.protocols.len();
                let relock = r.chance(5);
                let mut ds: Vec<usize> = (0..devs)
                    .filter(|d| relock || !held.contains(d))
                    .filter(|_| r.chance(40))
                    .collect();
                if ds.is_empty() {
                    let free: Vec<usize> = (0..devs).filter(|d| !held.contains(d)).collect();
                    if free.is_empty() && !relock {
                        out.push(Stmt::Wait(100));
                        continue;
                    }
                    ds.push(if free.is_empty() {
                        r.below(devs)
                    } else {
                        free[r.below(free.len())]
                    });
                }
                let mut inner_held = held.to_vec();
                inner_held.extend(ds.iter().copied());
                let n = 1 + r.below(3);
                let inner = gen_block(r, p, n, depth + 1, &inner_held);
                Stmt::Lock(ds, inner)
            }
            5 => {
                let n = 1 + r.below(2);
                let a = gen_block(r, p, n, depth + 1, held);
                let b = if r.chance(50) {
                    gen_block(r, p, 1, depth + 1, held)
                } else {
                    Vec::new()
                };
                Stmt::If(r.below(p.sensors), a, b)
            }
            _ => {
                let k = 1 + r.below(3) as u32;
                let n = 1 + r.below(2);
                Stmt::Repeat(k, gen_block(r, p, n, depth + 1, held))
            }
        };
        out.push(s);
    }
    out
}

fn order<T>(v: Vec<T>, reverse: bool) -> Vec<T> {
    if reverse {
        v.into_iter().rev().collect()
    } else {
        v
    }
}

fn render(p: &Prog, v: &Variant) -> String {
    let x = &v.prefix;
    let mut s = String::new();
    let _ = writeln!(s, "platform {x}Gen {{");
    let mut members = Vec::new();
    for i in 0..p.sensors {
        members.push(format!("    sensor {x}s{i}: bool"));
    }
    members.push(format!("    actuator {x}drive(left: real, right: real)"));
    for (d, st) in p.stateful.iter().enumerate() {
        members.push(format!(
            "    device {x}d{d}{}",
            match (*st, if v.no_restore_cost { 0 } else { p.restore_ms }) {
                (false, _) => String::new(),
                (true, 0) => " stateful".to_string(),
                (true, ms) => format!(" stateful restore {ms}ms"),
            }
        ));
    }
    for (i, o) in p.ops.iter().enumerate() {
        let uses: Vec<String> = o.uses.iter().map(|d| format!("{x}d{d}")).collect();
        let takes = if o.takes > 0 {
            format!(" takes {}ms", o.takes)
        } else {
            String::new()
        };
        members.push(format!(
            "    op {x}op{i}() uses {}{takes}{}",
            uses.join(", "),
            if o.atomic { " atomic" } else { "" }
        ));
    }
    for m in order(members, v.reorder) {
        let _ = writeln!(s, "{m}");
    }
    let _ = writeln!(s, "}}\n\nprogram {x}P on {x}Gen {{");
    let res: Vec<String> = p
        .protocols
        .iter()
        .enumerate()
        .map(|(d, pr)| {
            let name = match (v.all_ceiling, pr) {
                (true, _) | (_, 2) => "ceiling",
                (_, 1) => "inherit",
                _ => "none",
            };
            format!("    resource {x}d{d}: {name}")
        })
        .collect();
    for r in order(res, v.reorder) {
        let _ = writeln!(s, "{r}");
    }
    let states: Vec<String> = p
        .states
        .iter()
        .enumerate()
        .map(|(si, behs)| {
            let mut st = format!(
                "\n    {}state {x}S{si} {{\n",
                if si == 0 { "initial " } else { "" }
            );
            let bs: Vec<String> = behs
                .iter()
                .enumerate()
                .map(|(bi, b)| render_beh(p, v, bi, b))
                .collect();
            for b in order(bs, v.reorder) {
                st.push_str(&b);
            }
            st.push_str("    }\n");
            st
        })
        .collect();
    for st in order(states, v.reorder) {
        s.push_str(&st);
    }
    s.push_str("}\n");
    s
}

fn uses_of(p: &Prog, body: &[Stmt], out: &mut Vec<usize>) {
    for st in body {
        match st {
            Stmt::Op(o) => {
                if let Some(op) = p.ops.get(*o) {
                    out.extend(op.uses.iter().copied());
                }
            }
            Stmt::Lock(_, b) | Stmt::Repeat(_, b) => uses_of(p, b, out),
            Stmt::If(_, a, b) => {
                uses_of(p, a, out);
                uses_of(p, b, out);
            }
            _ => {}
        }
    }
}

fn render_beh(p: &Prog, v: &Variant, bi: usize, b: &Beh) -> String {
    let x = &v.prefix;
    let trig = match &b.trig {
        Trig::When(s) => format!("when {x}s{s}"),
        Trig::Always => "always".to_string(),
        Trig::Every(ms) => format!("every {ms}ms"),
    };
    let mut head = format!("        behavior {x}B{bi} priority {} {trig}", b.prio);
    if let Some(d) = b.deadline {
        let _ = write!(
            head,
            " deadline {}ms",
            d.saturating_add(v.deadline_extra_ms)
        );
    }
    let mut pres = b.preserves.clone();
    if v.add_preserves {
        uses_of(p, &b.body, &mut pres);
        pres.retain(|&d| p.stateful.get(d).copied().unwrap_or(false));
    }
    pres.sort_unstable();
    pres.dedup();
    if !pres.is_empty() {
        let names: Vec<String> = pres.iter().map(|d| format!("{x}d{d}")).collect();
        let _ = write!(head, " preserves {}", names.join(", "));
    }
    head.push_str(" {\n");
    render_block(&mut head, x, &b.body, 3);
    head.push_str("        }\n");
    head
}

fn render_block(out: &mut String, x: &str, body: &[Stmt], indent: usize) {
    let pad = "    ".repeat(indent);
    if body.is_empty() {
        let _ = writeln!(out, "{pad}{x}drive(0, 0)");
    }
    for st in body {
        match st {
            Stmt::Drive(ms) => {
                let _ = writeln!(out, "{pad}{x}drive(0.5, 0.5) for {ms}ms");
            }
            Stmt::Wait(ms) => {
                let _ = writeln!(out, "{pad}wait {ms}ms");
            }
            Stmt::Op(o) => {
                let _ = writeln!(out, "{pad}{x}op{o}()");
            }
            Stmt::Lock(ds, b) => {
                let names: Vec<String> = ds.iter().map(|d| format!("{x}d{d}")).collect();
                let _ = writeln!(out, "{pad}lock {} {{", names.join(", "));
                render_block(out, x, b, indent + 1);
                let _ = writeln!(out, "{pad}}}");
            }
            Stmt::If(s, a, b) => {
                let _ = writeln!(out, "{pad}if {x}s{s} {{");
                render_block(out, x, a, indent + 1);
                if b.is_empty() {
                    let _ = writeln!(out, "{pad}}}");
                } else {
                    let _ = writeln!(out, "{pad}}} else {{");
                    render_block(out, x, b, indent + 1);
                    let _ = writeln!(out, "{pad}}}");
                }
            }
            Stmt::Repeat(n, b) => {
                let _ = writeln!(out, "{pad}repeat {n} {{");
                render_block(out, x, b, indent + 1);
                let _ = writeln!(out, "{pad}}}");
            }
            Stmt::Goto(s) => {
                let _ = writeln!(out, "{pad}goto {x}S{s}");
            }
        }
    }
}

/// A program from `seed` built for lock contention that the checker accepts: several
/// behaviors per state, on distinct priorities, share devices under `ceiling`, `inherit` and
/// (where E0301 cannot apply) `none`; critical sections hold waits and timed ops; lower
/// behaviors call atomic ops; the higher ones are triggered by sensors a random history
/// toggles, the lowest runs `always` or on a short `every`. Locks nest only in ascending
/// device order (no E0304), never relock (no E0306), cover every op call (no E0305), and
/// every behavior `preserves` the stateful devices it uses (no E0303). Protocols that would
/// give E0301 are repaired to `inherit`, and deadlines are set from the analysis' own
/// ready-to-start bound plus a slack, so they pass. `size` (1..) scales devices, behaviors
/// and sections. Rarely rejected: the runtime's soundness tests count how often.
pub fn generate_contended(seed: u64, size: usize) -> String {
    generate_contended_with(seed, size, &Contended::default())
}

/// Options of [`generate_contended_with`].
#[derive(Clone, Debug, Default)]
pub struct Contended {
    /// Allow a `lock` right after other statements with no preemption point between (e.g.
    /// two sections back to back). Off by default: a lower behavior that releases and
    /// retakes a lock in one turn blocks a higher one across both sections, which H-block
    /// does not count (the runtime's ignored test `h_block_back_to_back_sections_...`).
    pub back_to_back_sections: bool,
    /// Allow non-atomic timed ops inside critical sections. Off by default: a higher
    /// behavior that preempts the holder aborts the op, which restarts (D-15), so a
    /// behavior blocked on the section waits for the lost attempt too, which H-block's
    /// `wcet(s)` does not count (the runtime's ignored test `h_block_restarted_op_...`).
    pub restartable_ops_in_sections: bool,
    /// Allow other statements (e.g. an atomic op) right after a `lock` block with no
    /// preemption point between. Off by default: the holder keeps the robot past the
    /// `Unlock` until its next preemption point, which H-block adds only for `ceiling`
    /// sections (`first(L)`), not to `item(L, s, R)` (the runtime's ignored test
    /// `h_block_atomic_run_after_a_section_...`).
    pub tail_after_sections: bool,
    /// Give stateful devices a 100 ms restore step (D-9). Off by default (no `restore`): a
    /// holder that `preserves` a device and is preempted again and again spends each resume
    /// on the restore step, which counts against the behavior it blocks and is not in
    /// `wcet(s)` (the runtime's ignored test `h_block_restore_steps_...`).
    pub restore_steps: bool,
}

/// [`generate_contended`] with options.
pub fn generate_contended_with(seed: u64, size: usize, opts: &Contended) -> String {
    let mut r = Rng::new(seed ^ 0xC0_17E5_7ED0);
    let mut p = build_contended(&mut r, size.max(1), opts);
    for behs in &mut p.states {
        for b in behs.iter_mut() {
            separate_sections(
                &mut b.body,
                !opts.back_to_back_sections,
                !opts.tail_after_sections,
            );
        }
    }
    p.restore_ms = if opts.restore_steps { 100 } else { 0 };
    let v = Variant::default();
    // E0301 names the `none` resource it is about; that one goes under `inherit`. Each round
    // repairs at least one device, so this ends.
    for _ in 0..=p.protocols.len() {
        let c = crate::pipeline::compile_str("contended.mbl", &render(&p, &v), &[]);
        let bad: Vec<usize> = c
            .diagnostics
            .iter()
            .filter(|d| d.code == "E0301")
            .filter_map(|d| inversion_device(&d.message))
            .collect();
        if bad.is_empty() {
            break;
        }
        for d in bad {
            if let Some(pr) = p.protocols.get_mut(d) {
                *pr = 1;
            }
        }
    }
    let c = crate::pipeline::compile_str("contended.mbl", &render(&p, &v), &[]);
    if let Some(a) = c.analysis.as_ref() {
        for (si, behs) in p.states.iter_mut().enumerate() {
            for (bi, b) in behs.iter_mut().enumerate() {
                let start = a.behavior(si, bi).map(|f| &f.start_blocking);
                if let Some(crate::ir::Bound::Ms(ms)) = start {
                    if r.chance(50) {
                        let slack = [0u64, 100, 500][r.below(3)];
                        let d = (ms + slack).max(100);
                        b.deadline = u32::try_from(d).ok();
                    }
                }
            }
        }
    }
    render(&p, &v)
}

/// Put a preemption point (a 100 ms drive) `before` every `lock` that follows other
/// statements of its block (so no lock is taken in the turn that released an earlier one or
/// ran an atomic op) and `after` every `lock` that other statements follow (so the holder
/// yields right after releasing).
fn separate_sections(body: &mut Vec<Stmt>, before: bool, after: bool) {
    let old = std::mem::take(body);
    let n = old.len();
    let mut out = Vec::with_capacity(n * 3);
    for (i, mut st) in old.into_iter().enumerate() {
        let is_lock = if let Stmt::Lock(_, inner) = &mut st {
            separate_sections(inner, before, after);
            true
        } else {
            false
        };
        let prev_drive = matches!(out.last(), Some(Stmt::Drive(_)));
        if is_lock && before && i > 0 && !prev_drive {
            out.push(Stmt::Drive(100));
        }
        out.push(st);
        if is_lock && after && i + 1 < n {
            out.push(Stmt::Drive(100));
        }
    }
    *body = out;
}

/// The device index in an E0301 message ("... wait on `d3` for as long as ...").
fn inversion_device(msg: &str) -> Option<usize> {
    let rest = &msg[msg.find("on `d")? + 5..];
    let end = rest.find('`')?;
    rest[..end].parse().ok()
}

fn build_contended(r: &mut Rng, size: usize, opts: &Contended) -> Prog {
    let sensors = 2 + r.below(2);
    let devices = 2 + r.below(size.min(3));
    let stateful: Vec<bool> = (0..devices).map(|_| r.chance(40)).collect();
    // Per device: a timed op (preemptible: it aborts and restarts, D-15), an atomic op (it
    // keeps its behavior the winner) and an instant op; then one two-device timed op.
    let mut ops = Vec::new();
    for d in 0..devices {
        ops.push(Op {
            uses: vec![d],
            takes: [100, 300, 500][r.below(3)],
            atomic: false,
        });
        ops.push(Op {
            uses: vec![d],
            takes: [100, 200, 300][r.below(3)],
            atomic: true,
        });
        ops.push(Op {
            uses: vec![d],
            takes: 0,
            atomic: false,
        });
    }
    ops.push(Op {
        uses: vec![0, 1],
        takes: 200,
        atomic: r.chance(30),
    });
    let protocols = (0..devices)
        .map(|_| match r.below(10) {
            0..=3 => 2,
            4..=7 => 1,
            _ => 0,
        })
        .collect();
    let nstates = if size >= 3 && r.chance(50) { 2 } else { 1 };
    let mut p = Prog {
        sensors,
        stateful,
        ops,
        protocols,
        states: Vec::new(),
        restore_ms: 100,
    };
    for s in 0..nstates {
        let nb = 2 + r.below(size.min(3) + 1);
        let mut prios: Vec<u32> = (1..=8).collect();
        let mut picked: Vec<u32> = (0..nb)
            .map(|_| prios.remove(r.below(prios.len())))
            .collect();
        picked.sort_unstable();
        let mut behs = Vec::new();
        // rank 0 is the lowest priority: the long-running holder others contend with.
        for (rank, prio) in picked.into_iter().enumerate() {
            let trig = if rank == 0 {
                if r.chance(50) {
                    Trig::Always
                } else {
                    Trig::Every([200, 500, 1000][r.below(3)])
                }
            } else if r.chance(80) {
                Trig::When(r.below(sensors))
            } else {
                Trig::Every([300, 700, 1500][r.below(3)])
            };
            let low = rank + 1 < nb;
            let mut body = Vec::new();
            let items = 1 + r.below(size.min(3));
            for _ in 0..items {
                if r.chance(80) {
                    body.push(contended_section(r, &p, opts, low, None, 0));
                } else if r.chance(50) {
                    body.push(Stmt::Drive([100, 300][r.below(2)]));
                } else {
                    body.push(Stmt::Wait([100, 300][r.below(2)]));
                }
            }
            if nstates > 1 && rank + 1 == nb && r.chance(30) {
                body.push(Stmt::Goto((s + 1) % nstates));
            }
            let mut preserves = Vec::new();
            uses_of(&p, &body, &mut preserves);
            preserves.retain(|&d| p.stateful.get(d).copied().unwrap_or(false));
            preserves.sort_unstable();
            preserves.dedup();
            behs.push(Beh {
                prio,
                trig,
                deadline: None,
                preserves,
                body,
            });
        }
        p.states.push(behs);
    }
    p
}

/// A `lock` of devices above `above` (ascending nesting: no lock-order cycle) with a body of
/// waits, atomic (and, with `opts`, restartable) ops on held devices, drives and nested sections. `low`:
/// a behavior with someone above it, whose sections are longer and use atomic ops more.
fn contended_section(
    r: &mut Rng,
    p: &Prog,
    opts: &Contended,
    low: bool,
    above: Option<usize>,
    depth: usize,
) -> Stmt {
    let devs = p.protocols.len();
    let first = above.map_or(0, |a| a + 1);
    // Bias towards devices 0 and 1, so that most behaviors contend on the same ones.
    let mut ds: Vec<usize> = (first..devs)
        .filter(|&d| r.chance(if d < 2 { 60 } else { 30 }))
        .collect();
    if ds.is_empty() {
        // callers only ask for a section when a device above `above` exists
        ds.push(first.min(devs.saturating_sub(1)));
    }
    let callable: Vec<usize> = (0..p.ops.len())
        .filter(|&o| p.ops[o].uses.iter().all(|d| ds.contains(d)))
        .filter(|&o| opts.restartable_ops_in_sections || p.ops[o].atomic || p.ops[o].takes == 0)
        .collect();
    let mut body = Vec::new();
    let n = 1 + r.below(3);
    for _ in 0..n {
        let k = r.below(10);
        let st = match k {
            0..=2 => Stmt::Wait(if low {
                [300, 500, 1000][r.below(3)]
            } else {
                [100, 200][r.below(2)]
            }),
            3..=6 if !callable.is_empty() => {
                let atomic: Vec<usize> = callable
                    .iter()
                    .copied()
                    .filter(|&o| p.ops[o].atomic)
                    .collect();
                if low && !atomic.is_empty() && r.chance(50) {
                    Stmt::Op(atomic[r.below(atomic.len())])
                } else {
                    Stmt::Op(callable[r.below(callable.len())])
                }
            }
            7 if depth == 0 && ds.iter().max().is_some_and(|&m| m + 1 < devs) => {
                contended_section(r, p, opts, low, ds.iter().max().copied(), depth + 1)
            }
            _ => Stmt::Drive([100, 200][r.below(2)]),
        };
        body.push(st);
    }
    Stmt::Lock(ds, body)
}
