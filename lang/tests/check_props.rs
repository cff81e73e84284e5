//! Properties of the checker: generated well-typed expressions check clean with the type they
//! were generated for (rules T-2 to T-10), ill-dimensioned sums are always E0207 (T-5), and no
//! mutation of the example programs makes the checker panic.

use mindart_lang::check::check_str;
use mindart_lang::syntax::ast::{self, StmtKind};
use mindart_lang::types::Type;
use proptest::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Ty {
    Bool,
    Int,
    Real,
    Length,
    Duration,
    Angle,
}

impl Ty {
    fn mbl(self) -> &'static str {
        match self {
            Ty::Bool => "bool",
            Ty::Int => "int",
            Ty::Real => "real",
            Ty::Length => "length",
            Ty::Duration => "duration",
            Ty::Angle => "angle",
        }
    }
    fn ty(self) -> Type {
        match self {
            Ty::Bool => Type::Bool,
            Ty::Int => Type::Int,
            Ty::Real => Type::Real,
            Ty::Length => Type::Length,
            Ty::Duration => Type::Duration,
            Ty::Angle => Type::Angle,
        }
    }
}

const NUMERIC: [Ty; 5] = [Ty::Int, Ty::Real, Ty::Length, Ty::Duration, Ty::Angle];

/// Names in scope of each type (declared by [`program`]).
fn names(t: Ty) -> &'static [&'static str] {
    match t {
        Ty::Bool => &["ir_front", "holding", "flag"],
        Ty::Int => &["count", "tries"],
        Ty::Real => &["gain"],
        Ty::Length => &["reach"],
        Ty::Duration => &["localize_time", "pause"],
        Ty::Angle => &["heading"],
    }
}

fn leaf(t: Ty) -> BoxedStrategy<String> {
    let lit: BoxedStrategy<String> = match t {
        Ty::Bool => prop_oneof![Just("true".to_string()), Just("false".to_string())].boxed(),
        Ty::Int => (0i64..1000).prop_map(|n| n.to_string()).boxed(),
        Ty::Real => (0u32..1000)
            .prop_map(|n| format!("{}.{}", n / 10, n % 10))
            .boxed(),
        Ty::Length => ((1u32..500), prop::sample::select(vec!["m", "cm", "mm"]))
            .prop_map(|(n, u)| format!("{n}{u}"))
            .boxed(),
        Ty::Duration => ((1u32..500), prop::sample::select(vec!["s", "ms"]))
            .prop_map(|(n, u)| format!("{n}{u}"))
            .boxed(),
        Ty::Angle => ((1u32..360), prop::sample::select(vec!["deg", "rad"]))
            .prop_map(|(n, u)| format!("{n}{u}"))
            .boxed(),
    };
    let name = prop::sample::select(names(t).to_vec()).prop_map(str::to_string);
    prop_oneof![lit, name].boxed()
}

/// An expression of type `t` (or, for `real`, possibly `int`: it fits).
fn expr(t: Ty, depth: u32) -> BoxedStrategy<String> {
    if depth == 0 {
        return leaf(t);
    }
    let d = depth - 1;
    let mut options: Vec<BoxedStrategy<String>> = vec![leaf(t)];
    match t {
        Ty::Bool => {
            options.push(expr(Ty::Bool, d).prop_map(|a| format!("not ({a})")).boxed());
            options.push(
                (
                    expr(Ty::Bool, d),
                    expr(Ty::Bool, d),
                    prop::sample::select(vec!["and", "or"]),
                )
                    .prop_map(|(a, b, o)| format!("({a}) {o} ({b})"))
                    .boxed(),
            );
            options.push(
                (
                    prop::sample::select(NUMERIC.to_vec()),
                    prop::sample::select(vec!["<", "<=", ">", ">=", "==", "!="]),
                )
                    .prop_flat_map(move |(nt, op)| {
                        (expr(nt, d), expr(nt, d)).prop_map(move |(a, b)| format!("{a} {op} {b}"))
                    })
                    .boxed(),
            );
            options.push(Just("seen.empty()".to_string()).boxed());
        }
        _ => {
            options.push(
                (expr(t, d), expr(t, d), prop::sample::select(vec!["+", "-"]))
                    .prop_map(|(a, b, o)| format!("({a} {o} {b})"))
                    .boxed(),
            );
            options.push(expr(t, d).prop_map(|a| format!("abs({a})")).boxed());
            options.push(
                (
                    expr(t, d),
                    expr(t, d),
                    prop::sample::select(vec!["min", "max"]),
                )
                    .prop_map(|(a, b, f)| format!("{f}({a}, {b})"))
                    .boxed(),
            );
            options.push(
                (expr(t, d), expr(t, d), expr(t, d))
                    .prop_map(|(a, b, c)| format!("clamp({a}, {b}, {c})"))
                    .boxed(),
            );
            options.push(expr(t, d).prop_map(|a| format!("-({a})")).boxed());
            if t == Ty::Int {
                options.push(
                    (
                        expr(Ty::Int, d),
                        expr(Ty::Int, d),
                        prop::sample::select(vec!["*", "/"]),
                    )
                        .prop_map(|(a, b, o)| format!("({a} {o} {b})"))
                        .boxed(),
                );
                options.push(Just("seen.len()".to_string()).boxed());
            } else if t == Ty::Real {
                // A quantity over one of its own dimension is a real.
                options.push(
                    prop::sample::select(vec![Ty::Length, Ty::Duration, Ty::Angle])
                        .prop_flat_map(move |q| {
                            (expr(q, d), expr(q, d)).prop_map(|(a, b)| format!("({a} / {b})"))
                        })
                        .boxed(),
                );
            } else {
                options.push(
                    (expr(t, d), expr(Ty::Real, d))
                        .prop_map(|(a, k)| format!("({a} * {k})"))
                        .boxed(),
                );
                options.push(
                    (expr(Ty::Int, d), expr(t, d))
                        .prop_map(|(k, a)| format!("({k} * {a})"))
                        .boxed(),
                );
                options.push(
                    (expr(t, d), expr(Ty::Real, d))
                        .prop_map(|(a, k)| format!("({a} / {k})"))
                        .boxed(),
                );
            }
            if t == Ty::Length {
                options.push(Just("seen.top().x".to_string()).boxed());
                options.push(Just("distance(seen.top(), (1m, 2m))".to_string()).boxed());
            }
        }
    }
    prop::strategy::Union::new(options).boxed()
}

fn program(body: &str) -> String {
    format!(
        "import \"mindart\"\n\nprogram P on MinDART {{\n    param pause: duration = 2s\n    param gain: real = 0.5\n    param reach: length = 70cm\n    param tries: int = 3\n    var flag: bool = false\n    var count: int = 0\n    var heading: angle = 0deg\n    var seen: stack<pos, 3>\n\n    initial state S {{\n        behavior B priority 1 always {{\n{body}\n        }}\n    }}\n}}\n"
    )
}

fn first_let_value(c: &mindart_lang::check::Compilation) -> Option<&ast::Expr> {
    let prog = c.checked.as_ref()?.program.as_ref()?;
    prog.members.iter().find_map(|m| match m {
        ast::ProgramMember::State(s) => {
            s.behaviors[0]
                .body
                .stmts
                .iter()
                .find_map(|st| match &st.kind {
                    StmtKind::Let { value, .. } => Some(value),
                    _ => None,
                })
        }
        _ => None,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// T-2..T-10: a generated expression of type `t` checks clean against `let v: t = e`, and
    /// its recorded type fits `t`.
    #[test]
    fn t5_well_typed_expressions_check_clean(
        (t, e) in prop::sample::select(vec![Ty::Bool, Ty::Int, Ty::Real, Ty::Length, Ty::Duration, Ty::Angle])
            .prop_flat_map(|t| (Just(t), expr(t, 3)))
    ) {
        let src = program(&format!("            let v: {} = {e}\n            wait 1s", t.mbl()));
        let c = check_str("gen.mbl", &src);
        let rendered: Vec<String> = c.diagnostics.iter().map(|d| mindart_lang::diag::render(d, &c.sources, false)).collect();
        prop_assert!(c.diagnostics.is_empty(), "{}\n{}", src, rendered.join("\n"));
        let value = first_let_value(&c).expect("the let");
        let found = c.checked.as_ref().unwrap().type_of(value).clone();
        prop_assert!(mindart_lang::check::fits(&found, &t.ty()), "{found} for {}", t.mbl());
        prop_assert!(found != Type::Error);
    }

    /// T-5: a sum of two quantities of different dimensions is E0207, whatever their shape.
    #[test]
    fn t5_sums_of_different_dimensions_are_e0207(
        (a, b) in (0usize..3, 1usize..3).prop_flat_map(|(i, k)| {
            let q = [Ty::Length, Ty::Duration, Ty::Angle];
            (expr(q[i], 2), expr(q[(i + k) % 3], 2))
        })
    ) {
        let src = program(&format!("            let v = {a} + {b}\n            wait 1s"));
        let c = check_str("gen.mbl", &src);
        prop_assert!(c.diagnostics.iter().any(|d| d.code == "E0207"), "{src}");
        prop_assert!(c.checked.is_none());
    }
}

/// Crude tokens of a source with its comments removed: words (with `.` so `0.5m` and
/// `seen.top` stay whole), string literals, two-character operators, single characters.
fn tokens(src: &str) -> Vec<String> {
    let text: String = src
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let cs: Vec<char> = text.chars().collect();
    let word = |c: char| c.is_alphanumeric() || c == '_' || c == '.';
    let mut out = Vec::new();
    let mut i = 0;
    while i < cs.len() {
        let c = cs[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        // A color literal `#green` is one token.
        if word(c) || (c == '#' && j < cs.len() && word(cs[j])) {
            while j < cs.len() && word(cs[j]) {
                j += 1;
            }
        } else if c == '"' {
            while j < cs.len() && cs[j] != '"' {
                j += 1;
            }
            j = (j + 1).min(cs.len());
        } else if j < cs.len()
            && matches!(
                (c, cs[j]),
                ('-', '>') | ('=', '=') | ('!', '=') | ('<', '=') | ('>', '=')
            )
        {
            j += 1;
        }
        out.push(cs[i..j].iter().collect());
        i = j;
    }
    out
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Dup(usize),
    Swap(usize, usize),
}

fn mutate(toks: &[String], muts: &[Mutation]) -> String {
    let mut v: Vec<&str> = toks.iter().map(String::as_str).collect();
    for m in muts {
        if v.is_empty() {
            break;
        }
        let n = v.len();
        match *m {
            Mutation::Delete(i) => {
                v.remove(i % n);
            }
            Mutation::Dup(i) => {
                let t = v[i % n];
                v.insert(i % n, t);
            }
            Mutation::Swap(i, j) => v.swap(i % n, j % n),
        }
    }
    v.join(" ")
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Delete),
        any::<usize>().prop_map(Mutation::Dup),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| Mutation::Swap(i, j)),
    ]
}

const FORAGER: &str = include_str!("../../examples/forager.mbl");
const STDLIB: &str = include_str!("../../stdlib/mindart.mbl");

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// The checker never panics on mutated programs, and every diagnostic it reports has a
    /// code, help, and a span inside its file.
    #[test]
    fn checker_never_panics_on_mutated_examples(
        which in 0usize..2,
        muts in prop::collection::vec(mutation(), 1..4),
    ) {
        let src = if which == 0 { FORAGER } else { STDLIB };
        let toks = tokens(src);
        let text = mutate(&toks, &muts);
        let c = check_str("mutant.mbl", &text);
        for d in &c.diagnostics {
            prop_assert!(!d.code.is_empty());
            let f = c.sources.get(d.primary.span.file);
            prop_assert!(d.primary.span.end as usize <= f.text.len());
            if d.code.starts_with("E02") || d.code.starts_with("W040") {
                prop_assert!(d.help.is_some(), "{} without help", d.code);
            }
        }
        prop_assert_eq!(c.checked.is_some(), !c.diagnostics.iter().any(|d| d.is_error()));
    }
}

#[test]
fn joined_tokens_of_the_forager_still_check() {
    // The mutation harness starts from a program that checks: joining tokens with spaces must
    // not change its meaning, or the mutations test nothing.
    let c = check_str("joined.mbl", &tokens(FORAGER).join(" "));
    assert!(
        c.diagnostics.is_empty(),
        "{:?}",
        c.diagnostics.first().map(|d| &d.message)
    );
}
