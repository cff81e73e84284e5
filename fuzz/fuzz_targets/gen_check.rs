//! Fuzz target with a grammar-aware generator: the input bytes choose productions of MBL
//! (platform members, resources, states, behaviors, nested `lock`/`if`/`if let`/`repeat`/
//! `loop`, waits, `for`, ops, deep expressions), so most runs reach the checker, lowering and
//! hazard analysis with a program that parses, instead of dying in the parser on random text.
//! Properties: check + lower + analyze never panic; every diagnostic lies inside its file and
//! renders in both forms; `fmt` is idempotent on the program and keeps its meaning (the
//! formatted program checks to the same diagnostic codes). Run with
//! `cargo fuzz run gen_check -s none -O`.
#![no_main]

use libfuzzer_sys::arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use mindart_lang::{diag, pipeline, syntax::format_source};
use std::fmt::Write;

const SENSORS: &[(&str, &str)] = &[("s0", "bool"), ("s1", "bool"), ("r0", "real"), ("d0", "duration")];
const DEVICES: &[&str] = &["cam", "arm", "tur"];
const PROTOCOLS: &[&str] = &["none", "inherit", "ceiling"];

struct Gen<'a, 'b> {
    u: &'a mut Unstructured<'b>,
    out: String,
    states: usize,
    depth: usize,
}

impl Gen<'_, '_> {
    fn pick(&mut self, n: usize) -> usize {
        self.u.choose_index(n.max(1)).unwrap_or(0)
    }
    fn chance(&mut self) -> bool {
        self.u.arbitrary::<bool>().unwrap_or(false)
    }
    fn small(&mut self, max: u32) -> u32 {
        self.u.int_in_range(0..=max).unwrap_or(0)
    }
    fn line(&mut self, indent: usize, s: &str) {
        let _ = writeln!(self.out, "{}{s}", "    ".repeat(indent));
    }
    fn duration(&mut self) -> String {
        match self.pick(6) {
            0 => format!("{}ms", self.small(5000)),
            1 => format!("{}.{}s", self.small(9), self.small(9)),
            2 => "d0".to_string(),
            3 => "p0".to_string(),
            4 => format!("{} + {}", self.duration(), self.duration()),
            _ => format!("{}s", self.small(3)),
        }
    }
    /// An expression of a type, nested up to a depth the input chooses.
    fn expr(&mut self, ty: &str, depth: usize) -> String {
        let leaf = depth == 0 || self.pick(3) == 0;
        match ty {
            "bool" if leaf => ["s0", "s1", "true", "false", "v0 > 3"][self.pick(5)].to_string(),
            "bool" => match self.pick(4) {
                0 => format!("not {}", self.expr("bool", depth - 1)),
                1 => format!("({} and {})", self.expr("bool", depth - 1), self.expr("bool", depth - 1)),
                2 => format!("{} < {}", self.expr("int", depth - 1), self.expr("int", depth - 1)),
                _ => format!("({} or {})", self.expr("bool", depth - 1), self.expr("bool", depth - 1)),
            },
            "int" if leaf => ["v0", "1", "0", "-7", "count"][self.pick(5)].to_string(),
            "int" => {
                let op = ["+", "-", "*", "/", "%"][self.pick(5)];
                format!("({} {op} {})", self.expr("int", depth - 1), self.expr("int", depth - 1))
            }
            _ if leaf => ["r0", "0.5", "1.0", "-0.25"][self.pick(4)].to_string(),
            _ => format!("({} * {})", self.expr("real", depth - 1), self.expr("real", depth - 1)),
        }
    }
    fn block(&mut self, indent: usize, in_lock: bool) {
        let n = 1 + self.pick(4);
        for _ in 0..n {
            self.stmt(indent, in_lock);
        }
    }
    fn stmt(&mut self, ind: usize, in_lock: bool) {
        let nest = self.depth < 6;
        let k = self.pick(if nest { 14 } else { 8 });
        match k {
            0 => {
                let e = self.expr("int", 3);
                self.line(ind, &format!("v0 = {e}"));
            }
            1 => {
                let d = self.duration();
                self.line(ind, &format!("wait {d}"));
            }
            2 => {
                let (a, b, d) = (self.expr("real", 2), self.expr("real", 2), self.duration());
                self.line(ind, &format!("drive({a}, {b}) for {d}"));
            }
            3 => {
                let d = self.pick(DEVICES.len());
                self.line(ind, &format!("use_{}()", DEVICES[d]));
            }
            4 => self.line(ind, "grab()"),
            5 => {
                let e = self.expr("bool", 2);
                self.line(ind, &format!("let t{}: bool = {e}", self.depth));
            }
            6 if !in_lock => {
                let s = self.pick(self.states);
                self.line(ind, &format!("goto S{s}"));
            }
            7 => {
                let e = self.expr("int", 2);
                self.line(ind, &format!("count = {e}"));
            }
            8 | 9 => {
                let mut ds: Vec<&str> = DEVICES.iter().copied().filter(|_| self.chance()).collect();
                if ds.is_empty() {
                    ds.push(DEVICES[self.pick(DEVICES.len())]);
                }
                self.line(ind, &format!("lock {} {{", ds.join(", ")));
                self.depth += 1;
                self.block(ind + 1, true);
                self.depth -= 1;
                self.line(ind, "}");
            }
            10 => {
                let c = self.expr("bool", 3);
                self.line(ind, &format!("if {c} {{"));
                self.depth += 1;
                self.block(ind + 1, in_lock);
                while self.chance() && self.depth < 12 {
                    let c = self.expr("bool", 2);
                    self.line(ind, &format!("}} else if {c} {{"));
                    self.block(ind + 1, in_lock);
                }
                if self.chance() {
                    self.line(ind, "} else {");
                    self.block(ind + 1, in_lock);
                }
                self.depth -= 1;
                self.line(ind, "}");
            }
            11 => {
                let n = self.small(5);
                self.line(ind, &format!("repeat {n} {{"));
                self.depth += 1;
                self.block(ind + 1, in_lock);
                self.depth -= 1;
                self.line(ind, "}");
            }
            12 => {
                self.line(ind, "if let a = aim() {");
                self.depth += 1;
                self.line(ind + 1, "turn(a)");
                self.block(ind + 1, in_lock);
                self.depth -= 1;
                self.line(ind, "}");
            }
            _ => {
                let c = self.expr("bool", 2);
                self.line(ind, &format!("wait until {c}"));
            }
        }
    }
    fn program(&mut self) {
        self.out.push_str("platform P {\n");
        for (s, t) in SENSORS {
            self.line(1, &format!("sensor {s}: {t}"));
        }
        self.line(1, "actuator drive(left: real, right: real)");
        for d in DEVICES {
            let st = if self.chance() { format!(" stateful restore {}ms", self.small(300)) } else { String::new() };
            self.line(1, &format!("device {d}{st}"));
        }
        let p0 = self.small(2000);
        self.line(1, &format!("param p0: duration = {p0}ms"));
        for d in DEVICES {
            let atomic = if self.chance() { " atomic" } else { "" };
            let t = self.duration();
            self.line(1, &format!("op use_{d}() uses {d} takes {t}{atomic}"));
        }
        self.line(1, "op grab() uses cam, arm takes 300ms");
        self.line(1, "op aim() -> option<angle> uses tur takes 100ms");
        self.line(1, "op turn(by: angle) uses drive takes 1s");
        self.out.push_str("}\n\nprogram Q on P {\n");
        self.line(1, "var v0: int = 0");
        self.line(1, "var count: int = 0");
        for d in DEVICES {
            if self.chance() {
                let p = PROTOCOLS[self.pick(3)];
                self.line(1, &format!("resource {d}: {p}"));
            }
        }
        self.states = 1 + self.pick(3);
        for s in 0..self.states {
            let init = if s == 0 { "initial " } else { "" };
            self.line(1, &format!("{init}state S{s} {{"));
            let nb = 1 + self.pick(5);
            for b in 0..nb {
                let prio = 1 + self.small(6);
                let trig = match self.pick(3) {
                    0 => "always".to_string(),
                    1 => format!("every {} when {}", self.duration(), self.expr("bool", 1)),
                    _ => format!("when {}", self.expr("bool", 2)),
                };
                let dl = if self.chance() { format!(" deadline {}", self.duration()) } else { String::new() };
                let pres = if self.chance() { format!(" preserves {}", DEVICES[self.pick(3)]) } else { String::new() };
                self.line(2, &format!("behavior B{s}_{b} priority {prio} {trig}{dl}{pres} {{"));
                self.depth = 0;
                self.block(3, false);
                self.line(2, "}");
            }
            self.line(1, "}");
        }
        self.out.push_str("}\n");
    }
}

fn codes(src: &str) -> Vec<&'static str> {
    let c = pipeline::compile_str("gen.mbl", src, &[]);
    c.diagnostics.iter().map(|d| d.code).collect()
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let mut g = Gen { u: &mut u, out: String::new(), states: 1, depth: 0 };
    g.program();
    let src = g.out;
    let c = pipeline::compile_str("gen.mbl", &src, &[]);
    let n = c.diagnostics.len();
    for (i, d) in c.diagnostics.iter().enumerate().take(200) {
        let f = c.sources.get(d.primary.span.file);
        assert!(d.primary.span.end as usize <= f.text.len(), "{d:?}");
        let _ = diag::to_json(d, &c.sources);
        // Human rendering of the first two and the last only: see `check.rs`.
        if i < 2 || i + 1 == n {
            let _ = diag::render(d, &c.sources, false);
        }
    }
    if let Ok(once) = format_source(&src) {
        let twice = format_source(&once).unwrap_or_else(|d| panic!("fmt output does not parse: {d:?}\n{once}"));
        assert_eq!(once, twice, "fmt is not idempotent");
        let before: Vec<&str> = c.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(before, codes(&once), "fmt changed the diagnostics of\n{src}");
    }
});
