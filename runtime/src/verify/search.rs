//! Breadth-first search over the schedules of the tick semantics (rules V-1, V-2, V-4 of
//! `docs/spec.md`): each node is the real [`Interp`] with the nondeterministic port and the
//! hazard monitor after some ticks; its successors are one tick under every answer of the
//! port (the tick's choice tree is enumerated by re-running the tick with the next choice
//! vector, odometer style). States are deduplicated by their normalized key; the first visit
//! of a key is at its least depth, so a later visit is skipped (it can reach nothing new
//! within the horizon) and every witness found is a shortest one.
//!
//! Owns the search and its limits; reports what it found as node ids into its path tree.

use super::live::Liveness;
use super::monitor::{Kind, Monitor, MonitorSink};
use super::port::NondetPort;
use crate::interp::Interp;
use crate::trace::NoTrace;
use mindart_lang::ir::Module;
use std::collections::{BTreeMap, HashMap};

/// A fast non-cryptographic hasher for the visited set (keys are the search's own bytes, not
/// adversarial input): FxHash's multiply-rotate over 8-byte words.
#[derive(Default, Clone, Copy)]
struct KeyHasher(u64);

impl std::hash::Hasher for KeyHasher {
    fn write(&mut self, bytes: &[u8]) {
        const K: u64 = 0x51_7c_c1_b7_27_22_0a_95;
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            let mut w = [0u8; 8];
            w.copy_from_slice(c);
            self.0 = (self.0.rotate_left(5) ^ u64::from_le_bytes(w)).wrapping_mul(K);
        }
        for &b in chunks.remainder() {
            self.0 = (self.0.rotate_left(5) ^ u64::from(b)).wrapping_mul(K);
        }
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

type KeyMap<V> = HashMap<Box<[u8]>, V, std::hash::BuildHasherDefault<KeyHasher>>;

/// Search limits.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Ticks are at `0, dt, 2dt, ...` below the horizon.
    pub horizon_ms: u32,
    pub dt_ms: u32,
    /// Stop (and say so) after this many distinct states.
    pub max_states: usize,
}

/// One node of the path tree: its parent and the choices of the tick that led to it.
#[derive(Clone, Debug)]
pub struct Node {
    pub parent: u32,
    pub choices: Box<[u8]>,
}

/// The worst value of a measurement and the first (shallowest) node that shows it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Worst {
    pub ms: u64,
    pub node: Option<u32>,
}

impl Worst {
    fn see(&mut self, ms: u64, node: impl FnOnce() -> u32) {
        if ms > self.ms || (self.node.is_none() && ms > 0) {
            self.ms = ms.max(self.ms);
            self.node = Some(node());
        }
    }
}

/// What one behavior showed over all explored schedules.
#[derive(Clone, Copy, Debug, Default)]
pub struct Measured {
    /// D-20: the most blocking within one activation.
    pub blocking: Worst,
    /// The blocking an activation had when it started (the ready-to-start time due to lower
    /// priority work).
    pub start_blocking: Worst,
    /// The longest ready-to-start time.
    pub ready_to_start: Worst,
    /// Whether it ever started.
    pub started: bool,
}

/// The outcome of a search.
pub struct Explored {
    pub nodes: Vec<Node>,
    /// Per `(state, behavior)`.
    pub measured: BTreeMap<(usize, usize), Measured>,
    /// Per `(state, kind)`: the shallowest node showing it.
    pub violations: BTreeMap<(usize, Kind), u32>,
    pub states: usize,
    pub transitions: u64,
    /// The depth (ticks) fully explored.
    pub depth: u32,
    /// The state limit cut the search short.
    pub truncated: bool,
    /// Bytes held by the visited set's keys at the end.
    pub key_bytes: usize,
    /// Distinct keys (states differing only in measurements count once).
    pub cores: usize,
}

impl Explored {
    /// The choices of each tick from the root to `node`.
    pub fn path(&self, node: u32) -> Vec<Box<[u8]>> {
        let mut out = Vec::new();
        let mut n = node;
        while n != 0 {
            let Some(x) = self.nodes.get(n as usize) else {
                break;
            };
            out.push(x.choices.clone());
            n = x.parent;
        }
        out.reverse();
        out
    }
}

/// A measurement vector reached for a key, with the level and the index in that level's
/// frontier of its state.
type Seen = (Box<[u64]>, u32, usize);

struct Live<'m> {
    node: u32,
    interp: Interp<'m>,
    port: NondetPort,
    mon: Monitor,
}

/// The next choice vector after `taken` in the tick's choice tree, if any.
fn advance(taken: &[u8], domains: &[u8]) -> Option<Vec<u8>> {
    let i = (0..taken.len())
        .rev()
        .find(|&i| taken[i] + 1 < domains[i])?;
    let mut next = taken[..i].to_vec();
    next.push(taken[i] + 1);
    Some(next)
}

/// The measurements of a state (V-2): per behavior of the current state, how long a ready
/// one with a deadline has waited to start and how much blocking its activation has had. Everything that
/// follows adds to them alike, so a state with larger measurements dominates.
fn measures(interp: &Interp, m: &Module, now: u32, out: &mut Vec<u64>) {
    out.clear();
    let Some(st) = m.states.get(interp.state()) else {
        return;
    };
    for (b, beh) in st.behaviors.iter().enumerate() {
        match interp.activation(b) {
            Some(a) if a.ready => {
                let waited = now.saturating_sub(a.ready_since) as u64;
                out.push(if beh.deadline_ms.is_some() { waited } else { 0 });
                out.push(a.blocking_ms);
            }
            Some(a) if a.started => {
                out.push(0);
                out.push(a.blocking_ms);
            }
            _ => {
                out.push(0);
                out.push(0);
            }
        }
    }
}

fn dominates(a: &[u64], b: &[u64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x >= y)
}

/// The interpreter's part of the key, with only its live vars and locals (V-2a).
fn interp_key(lv: &Liveness, interp: &Interp, left: u32, vars: &mut Vec<bool>, key: &mut Vec<u8>) {
    let state = interp.state();
    let pc = |b: usize| interp.activation(b).filter(|a| a.started).map(|a| a.pc);
    lv.live_vars(state, &pc, vars);
    interp.state_key(left, vars, &|b, pc, l| lv.live_local(state, b, pc, l), key);
}

pub fn explore(m: &Module, lim: &Limits) -> Explored {
    let dt = lim.dt_ms.max(1);
    let max_depth = lim.horizon_ms / dt;
    let mut ex = Explored {
        nodes: vec![Node {
            parent: 0,
            choices: Box::new([]),
        }],
        measured: BTreeMap::new(),
        violations: BTreeMap::new(),
        states: 1,
        transitions: 0,
        depth: 0,
        truncated: false,
        key_bytes: 0,
        cores: 1,
    };
    // Per key, the measurement vectors seen, none dominated by another (V-2).
    // With each, where in the next level's frontier its state waits (this level only).
    let mut visited: KeyMap<Vec<Seen>> = KeyMap::default();
    let mut meas = Vec::new();
    let root = Live {
        node: 0,
        interp: Interp::new(m),
        port: NondetPort::new(m),
        mon: Monitor::new(m),
    };
    let mut key = Vec::new();
    let span = max_depth * dt;
    let lv = Liveness::new(m);
    let mut live_vars = Vec::new();
    interp_key(&lv, &root.interp, span, &mut live_vars, &mut key);
    root.port.state_key(0, span, &mut key);
    root.mon.state_key(&mut key);
    measures(&root.interp, m, 0, &mut meas);
    visited.insert(
        key.clone().into_boxed_slice(),
        vec![(meas.clone().into_boxed_slice(), 0, 0)],
    );
    let mut frontier = vec![Some(root)];
    let mut before = Vec::new();
    let mut wait_before = Vec::new();
    'levels: for depth in 0..max_depth {
        let now = depth * dt;
        let mut next: Vec<Option<Live>> = Vec::new();
        for live in frontier.drain(..).flatten() {
            let state = live.interp.state();
            let n_beh = m.states.get(state).map_or(0, |s| s.behaviors.len());
            before.clear();
            before.extend((0..n_beh).map(|b| {
                live.interp
                    .activation(b)
                    .filter(|a| a.ready)
                    .map_or((now, 0), |a| (a.ready_since, a.blocking_ms))
            }));
            super::monitor::waiting(&live.interp, &mut wait_before);
            let mut choices: Vec<u8> = Vec::new();
            loop {
                let mut interp = live.interp.clone();
                let mut port = live.port.clone();
                let mut mon = live.mon.clone();
                port.begin_tick(&live.interp, &choices);
                let mut inner = NoTrace;
                let mut sink = MonitorSink {
                    m,
                    mon: &mut mon,
                    inner: &mut inner,
                    before: &before,
                    now,
                    found: Vec::new(),
                    starts: Vec::new(),
                    finished: None,
                };
                interp.tick(&mut port, now, dt, &mut sink);
                let (mut found, starts) = (sink.found, sink.starts);
                if let Some(w) = super::monitor::winner(&interp, state, &wait_before, sink.finished)
                {
                    super::monitor::inversions(m, &interp, state, w, &mut found);
                }
                ex.transitions += 1;
                let taken = port.taken();
                let domains = port.domains.clone();
                key.clear();
                let left = span.saturating_sub(now + dt);
                interp_key(&lv, &interp, left, &mut live_vars, &mut key);
                port.state_key(now + dt, left, &mut key);
                mon.state_key(&mut key);
                measures(&interp, m, now + dt, &mut meas);
                let level = depth + 1;
                let fresh = match visited.get_mut(key.as_slice()) {
                    None => {
                        visited.insert(
                            key.clone().into_boxed_slice(),
                            vec![(meas.clone().into_boxed_slice(), level, next.len())],
                        );
                        ex.key_bytes += key.len() + meas.len() * 8;
                        true
                    }
                    Some(seen) => {
                        if seen.iter().any(|(v, _, _)| dominates(v, &meas)) {
                            false
                        } else {
                            // A state of this level it dominates need not be expanded.
                            seen.retain(|(v, l, i)| {
                                let gone = dominates(&meas, v);
                                if gone && *l == level {
                                    if let Some(x) = next.get_mut(*i) {
                                        *x = None;
                                    }
                                }
                                !gone
                            });
                            seen.push((meas.clone().into_boxed_slice(), level, next.len()));
                            ex.key_bytes += meas.len() * 8;
                            true
                        }
                    }
                };
                let mut node: Option<u32> = None;
                let nodes = &mut ex.nodes;
                let mut id = || {
                    *node.get_or_insert_with(|| {
                        nodes.push(Node {
                            parent: live.node,
                            choices: taken.clone().into_boxed_slice(),
                        });
                        (nodes.len() - 1) as u32
                    })
                };
                for k in found {
                    ex.violations.entry((state, k)).or_insert_with(&mut id);
                }
                for (b, wait, blocking) in starts {
                    let e = ex.measured.entry((state, b)).or_default();
                    e.started = true;
                    e.start_blocking.see(blocking, &mut id);
                    e.ready_to_start.see(wait, &mut id);
                }
                // Cumulative along the path, but every transition is evaluated and the
                // activation's blocking is in the key, so the maximum over all transitions
                // is the worst case; a tick ending in a `goto` still counts (D-20 before D-19).
                for st in interp.stats().iter().filter(|x| x.state == state) {
                    let e = ex.measured.entry((state, st.behavior)).or_default();
                    e.blocking.see(st.max_blocking_ms, &mut id);
                }
                if fresh {
                    let nid = id();
                    ex.states += 1;
                    next.push(Some(Live {
                        node: nid,
                        interp,
                        port,
                        mon,
                    }));
                    if ex.states >= lim.max_states {
                        ex.truncated = true;
                        break 'levels;
                    }
                }
                let Some(c) = advance(&taken, &domains) else {
                    break;
                };
                choices = c;
            }
        }
        ex.depth = depth + 1;
        ex.cores = visited.len();
        if std::env::var_os("VERIFY_DEBUG").is_some() {
            let mut per = std::collections::BTreeMap::new();
            for k in visited.keys() {
                *per.entry(k.first().copied().unwrap_or(0)).or_insert(0usize) += 1;
            }
            eprintln!("depth {depth}: per state {per:?}");
            if let Some((k, v)) = visited.iter().max_by_key(|(_, v)| v.len()) {
                eprintln!(
                    "depth {depth}: {} cores, biggest {} {:?} {:?}",
                    visited.len(),
                    v.len(),
                    k,
                    v
                );
            }
        }
        frontier = next;
        if frontier.iter().all(Option::is_none) {
            ex.depth = max_depth;
            break;
        }
    }
    ex
}
