//! Generated MBL programs full of expressions, for the value-equivalence tests (rules
//! D-arith, D-builtin, D-random): mixed int/real/angle operands, every builtin, and
//! extremes (±2^31, 2^24 + 1, 1e30, ±inf, NaN, 1e30 rad).
//!
//! Each generated constant expression `E_k` appears twice: as the default of a param
//! `e_k` (so lowering's constant folder computes it) and as a command argument evaluated at
//! run time (by the interpreter, or by the firmware from its `Params`), each followed by a
//! command passing the folded `e_k`. So the command log holds `(run time, folded)` pairs, and
//! the interpreter's and the firmware's logs must be equal bit for bit. Then the behavior
//! draws `random` over mixed bounds (run time only: T-15 keeps `random` out of params).
//! Shared (by `#[path]`) between `firmware-tests/build.rs` and the tests.

/// The platform: one output actuator per representation.
pub const PLATFORM: &str = r#"platform Calc {
    sensor tick: bool
    actuator out_i(v: int)
    actuator out_r(v: real)
    actuator out_a(v: angle)
    actuator out_b(v: bool)
}
"#;

/// The extreme operands every program has, as params (name, type, default).
const BASE: &[(&str, &str, &str)] = &[
    ("i_max", "int", "2147483647"),
    ("i_min", "int", "-2147483647 - 1"),
    ("i_2_24", "int", "16777217"),
    ("i3", "int", "3"),
    ("i_neg", "int", "-7"),
    ("i0", "int", "0"),
    ("r_half", "real", "0.5"),
    ("r_neg", "real", "-2.75"),
    (
        "r_big",
        "real",
        "1000000000.0 * 1000000000.0 * 1000000000.0 * 1000.0",
    ),
    ("r_inf", "real", "r_big * r_big"),
    ("r_nan", "real", "r_inf - r_inf"),
    ("r_2_24", "real", "16777216.0"),
    ("a_q", "angle", "90deg"),
    ("a_neg", "angle", "-3rad"),
    (
        "a_huge",
        "angle",
        "1000000000rad * 1000000000.0 * 1000000000.0 * 1000.0",
    ),
    ("a_inf", "angle", "a_huge * r_big * r_big"),
];

/// Representations the generator produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Int,
    Real,
    Angle,
    Bool,
}

impl Ty {
    fn name(self) -> &'static str {
        match self {
            Ty::Int => "int",
            Ty::Real => "real",
            Ty::Angle => "angle",
            Ty::Bool => "bool",
        }
    }
    fn out(self) -> &'static str {
        match self {
            Ty::Int => "out_i",
            Ty::Real => "out_r",
            Ty::Angle => "out_a",
            Ty::Bool => "out_b",
        }
    }
}

/// xorshift64*: deterministic, dependency-free (the build script has no `rand`).
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[self.below(xs.len())]
    }
}

fn leaf(ty: Ty, r: &mut Rng) -> String {
    match ty {
        Ty::Int => r
            .pick(&["i_max", "i_min", "i_2_24", "i3", "i_neg", "i0", "2", "1"])
            .into(),
        Ty::Real => r
            .pick(&[
                "r_half", "r_neg", "r_big", "r_inf", "r_nan", "r_2_24", "1.5", "0.0",
            ])
            .into(),
        Ty::Angle => r
            .pick(&["a_q", "a_neg", "a_huge", "a_inf", "1rad", "0rad"])
            .into(),
        Ty::Bool => r.pick(&["true", "false"]).into(),
    }
}

/// A real-valued operand: a real or, often, an int (the mix the checker widens).
fn num(r: &mut Rng, depth: u32) -> String {
    if r.below(2) == 0 {
        gen(Ty::Int, r, depth)
    } else {
        gen(Ty::Real, r, depth)
    }
}

fn length(r: &mut Rng, depth: u32) -> String {
    format!("({} * 1m)", num(r, depth))
}

/// An expression of representation `ty`, at most `depth` operators deep.
pub fn gen(ty: Ty, r: &mut Rng, depth: u32) -> String {
    if depth == 0 || r.below(4) == 0 {
        return leaf(ty, r);
    }
    let d = depth - 1;
    let arith = ["+", "-", "*", "/"];
    match ty {
        Ty::Int => match r.below(6) {
            0 => format!(
                "({} {} {})",
                gen(Ty::Int, r, d),
                r.pick(&arith),
                gen(Ty::Int, r, d)
            ),
            1 => format!("(-{})", gen(Ty::Int, r, d)),
            2 => format!("abs({})", gen(Ty::Int, r, d)),
            3 => format!("min({}, {})", gen(Ty::Int, r, d), gen(Ty::Int, r, d)),
            4 => format!("max({}, {})", gen(Ty::Int, r, d), gen(Ty::Int, r, d)),
            _ => format!(
                "clamp({}, {}, {})",
                gen(Ty::Int, r, d),
                gen(Ty::Int, r, d),
                gen(Ty::Int, r, d)
            ),
        },
        Ty::Real => match r.below(10) {
            // at least one side real: a mixed or a real operation
            0 | 1 => format!("({} {} {})", num(r, d), r.pick(&arith), gen(Ty::Real, r, d)),
            2 => format!("({} {} {})", gen(Ty::Real, r, d), r.pick(&arith), num(r, d)),
            3 => format!("abs({})", gen(Ty::Real, r, d)),
            4 => format!("min({}, {})", num(r, d), gen(Ty::Real, r, d)),
            5 => format!("max({}, {})", gen(Ty::Real, r, d), num(r, d)),
            6 => format!(
                "clamp({}, {}, {})",
                num(r, d),
                gen(Ty::Real, r, d),
                num(r, d)
            ),
            7 => format!(
                "(distance(({}, {}), ({}, {})) / 1m)",
                length(r, d),
                length(r, d),
                length(r, d),
                length(r, d)
            ),
            8 => format!("({} / {})", gen(Ty::Angle, r, d), gen(Ty::Angle, r, d)),
            _ => format!("(-{})", gen(Ty::Real, r, d)),
        },
        Ty::Angle => match r.below(7) {
            0 => format!(
                "({} {} {})",
                gen(Ty::Angle, r, d),
                r.pick(&["+", "-"]),
                gen(Ty::Angle, r, d)
            ),
            1 => format!("({} * {})", gen(Ty::Angle, r, d), num(r, d)),
            2 => format!("({} * 1rad)", num(r, d)),
            3 => format!(
                "bearing(({}, {}, {}), ({}, {}))",
                length(r, d),
                length(r, d),
                gen(Ty::Angle, r, d),
                length(r, d),
                length(r, d)
            ),
            4 => format!("min({}, {})", gen(Ty::Angle, r, d), gen(Ty::Angle, r, d)),
            5 => format!("abs({})", gen(Ty::Angle, r, d)),
            _ => format!(
                "clamp({}, {}, {})",
                gen(Ty::Angle, r, d),
                gen(Ty::Angle, r, d),
                gen(Ty::Angle, r, d)
            ),
        },
        Ty::Bool => {
            let cmp = ["<", "<=", ">", ">=", "==", "!="];
            match r.below(6) {
                0 => format!("({} {} {})", num(r, d), r.pick(&cmp), num(r, d)),
                1 => format!(
                    "({} {} {})",
                    gen(Ty::Int, r, d),
                    r.pick(&cmp),
                    gen(Ty::Int, r, d)
                ),
                2 => format!(
                    "({} {} {})",
                    gen(Ty::Angle, r, d),
                    r.pick(&cmp),
                    gen(Ty::Angle, r, d)
                ),
                3 => format!(
                    "({} {} {})",
                    gen(Ty::Bool, r, d),
                    r.pick(&["and", "or"]),
                    gen(Ty::Bool, r, d)
                ),
                4 => format!("(not {})", gen(Ty::Bool, r, d)),
                _ => format!(
                    "({} {} {})",
                    gen(Ty::Bool, r, d),
                    r.pick(&["==", "!="]),
                    gen(Ty::Bool, r, d)
                ),
            }
        }
    }
}

/// A program with `n` constant expressions (each folded and evaluated at run time), then
/// `random` draws over mixed bounds, every tick. Returns the source and each expression's
/// representation, in command order.
pub fn program(seed: u64, n: usize) -> (String, Vec<Ty>) {
    let mut r = Rng::new(seed);
    let mut src = String::from(PLATFORM);
    src.push_str(&format!("program Exprs{seed} on Calc {{\n"));
    for (name, ty, def) in BASE {
        src.push_str(&format!("    param {name}: {ty} = {def}\n"));
    }
    // The issue-10 regressions, evaluated at run time from vars (no folding possible): real
    // division by an int literal (once emitted as `fdiv(x, (2i32 as f32))`, which failed
    // F-1's `-D warnings`), mixed `min`/`clamp` divided by 2, `random` over a mixed bound.
    src.push_str("    var vr: real = 2.5\n    var vn: int = 1\n    var vk: int = 3\n");
    let regressions = [
        "out_r(vr / 2)",
        "out_r(min(vn, 2.5) / 2)",
        "out_r(clamp(vk, 0.5, 10) / 2)",
        "out_r(random(min(vn, 2.5), 5))",
        "out_b(vn == 1.0)",
        "out_a(bearing((0m, 0m, a_huge), (1m, 1m)))",
    ];
    let mut tys = Vec::new();
    let mut exprs = Vec::new();
    for k in 0..n {
        let ty = [Ty::Int, Ty::Real, Ty::Angle, Ty::Bool][r.below(4)];
        // The parser refuses expressions nested past `MAX_EXPR_DEPTH` (E0110, S-16), and each
        // bracket of a `distance` of lengths is several levels: draw again until it fits.
        let mut e = gen(ty, &mut r, 4);
        while bracket_depth(&e) > MAX_BRACKETS {
            e = gen(ty, &mut r, 4);
        }
        src.push_str(&format!("    param e{k}: {} = {e}\n", ty.name()));
        tys.push(ty);
        exprs.push(e);
    }
    src.push_str("    initial state S {\n        behavior Eval priority 2 always {\n");
    for (k, (ty, e)) in tys.iter().zip(&exprs).enumerate() {
        src.push_str(&format!("            {}({e})\n", ty.out()));
        src.push_str(&format!("            {}(e{k})\n", ty.out()));
    }
    for line in regressions {
        src.push_str(&format!("            {line}\n"));
    }
    // The draws follow in the same turn (a second, lower behavior would never run: the
    // first is always wanting).
    for _ in 0..8 {
        let lo = num(&mut r, 2);
        let hi = num(&mut r, 2);
        src.push_str(&format!("            out_r(random({lo}, {hi}))\n"));
        let (lo, hi) = (gen(Ty::Int, &mut r, 2), gen(Ty::Int, &mut r, 2));
        src.push_str(&format!("            out_i(random({lo}, {hi}))\n"));
    }
    src.push_str("            wait 100ms\n        }\n    }\n}\n");
    (src, tys)
}

/// Seeds of the expression programs emitted at build time, and their sizes.
pub const EXPR_PROGRAMS: &[(u64, usize)] = &[(1, 120), (2, 120), (3, 120)];

/// Brackets a generated expression may nest: well inside the parser's E0110 limit.
const MAX_BRACKETS: usize = 10;

fn bracket_depth(e: &str) -> usize {
    let (mut d, mut m) = (0usize, 0usize);
    for c in e.chars() {
        match c {
            '(' => {
                d += 1;
                m = m.max(d);
            }
            ')' => d = d.saturating_sub(1),
            _ => {}
        }
    }
    m
}
