//! The grammar by round trip (S-1..S-13): parse ∘ format is the identity on ASTs (modulo
//! spans and expression ids), and format is idempotent on every shipped `.mbl` file.

use mindart_lang::source::{FileId, Span};
use mindart_lang::syntax::ast::*;
use mindart_lang::syntax::{format_file, format_source, parse_file};
use proptest::prelude::*;

/// Debug text with every span offset and expression id zeroed, comments and blank lines
/// dropped: two ASTs are equal modulo layout iff these are equal.
fn normal(f: &File) -> String {
    let mut f = f.clone();
    f.comments.clear();
    f.blank_lines.clear();
    f.span = Span::default();
    let s = format!("{f:?}");
    let mut out = String::with_capacity(s.len());
    let mut rest = s.as_str();
    while !rest.is_empty() {
        let hit = ["start: ", "end: ", "ExprId("]
            .iter()
            .filter_map(|k| rest.find(k).map(|i| (i, k.len())))
            .min();
        match hit {
            Some((i, k)) => {
                out.push_str(&rest[..i + k]);
                rest = &rest[i + k..];
                let digits = rest.chars().take_while(|c| c.is_ascii_digit()).count();
                out.push('0');
                rest = &rest[digits..];
            }
            None => {
                out.push_str(rest);
                break;
            }
        }
    }
    out
}

fn parse(src: &str) -> File {
    let mut id = 0;
    let (f, d) = parse_file(src, FileId(0), &mut id);
    assert!(d.is_empty(), "{src}\n{d:#?}");
    f
}

fn sp() -> Span {
    Span::default()
}
fn id(n: &str) -> Ident {
    Ident {
        name: n.to_string(),
        span: sp(),
    }
}
fn e(kind: ExprKind) -> Expr {
    Expr {
        id: ExprId(0),
        kind,
        span: sp(),
    }
}
fn paren(x: Expr) -> Expr {
    e(ExprKind::Paren(Box::new(x)))
}

fn name() -> impl Strategy<Value = Ident> {
    prop::sample::select(vec![
        "a", "b", "foo", "bar_2", "seen", "x", "notes", "orbit",
    ])
    .prop_map(id)
}

const OPS: [BinOp; 12] = [
    BinOp::Or,
    BinOp::And,
    BinOp::Eq,
    BinOp::Ne,
    BinOp::Lt,
    BinOp::Le,
    BinOp::Gt,
    BinOp::Ge,
    BinOp::Add,
    BinOp::Sub,
    BinOp::Mul,
    BinOp::Div,
];

fn prec(x: &Expr) -> u8 {
    match &x.kind {
        ExprKind::Binary { op, .. } => op.precedence(),
        ExprKind::Unary { .. } => 6,
        _ => 7,
    }
}

/// Build a binary node, parenthesising children the way the source must.
fn binary(op: BinOp, l: Expr, r: Expr) -> Expr {
    let p = op.precedence();
    let l = if prec(&l) < p || (p == 3 && prec(&l) == 3) {
        paren(l)
    } else {
        l
    };
    let r = if prec(&r) <= p { paren(r) } else { r };
    e(ExprKind::Binary {
        op,
        lhs: Box::new(l),
        rhs: Box::new(r),
    })
}

fn leaf() -> impl Strategy<Value = Expr> {
    let units = vec![
        Unit::M,
        Unit::Cm,
        Unit::Mm,
        Unit::S,
        Unit::Ms,
        Unit::Deg,
        Unit::Rad,
    ];
    prop_oneof![
        (0i64..100_000).prop_map(|v| e(ExprKind::Int(v))),
        prop::sample::select(vec![0.5, 1.25, 3.0, 0.1, 1e-7, 123456.75])
            .prop_map(|v| e(ExprKind::Real(v))),
        (
            prop::sample::select(vec![0.0, 2.0, 0.7, 1500.0]),
            prop::sample::select(units)
        )
            .prop_map(|(value, unit)| e(ExprKind::Quantity { value, unit })),
        any::<bool>().prop_map(|b| e(ExprKind::Bool(b))),
        Just(e(ExprKind::None)),
        name().prop_map(|n| e(ExprKind::Color(n.name))),
        name().prop_map(|n| e(ExprKind::Name(n))),
    ]
}

fn expr() -> impl Strategy<Value = Expr> {
    leaf().prop_recursive(4, 24, 3, |inner| {
        let args = prop::collection::vec(inner.clone(), 0..3);
        prop_oneof![
            (
                prop::sample::select(OPS.to_vec()),
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(op, l, r)| binary(op, l, r)),
            (any::<bool>(), inner.clone()).prop_map(|(not, x)| {
                let x = if prec(&x) < 6 { paren(x) } else { x };
                let op = if not { UnOp::Not } else { UnOp::Neg };
                e(ExprKind::Unary {
                    op,
                    operand: Box::new(x),
                })
            }),
            (inner.clone(), name()).prop_map(|(b, f)| {
                let b = if prec(&b) < 7 { paren(b) } else { b };
                e(ExprKind::Field {
                    base: Box::new(b),
                    field: f,
                })
            }),
            (inner.clone(), name(), args.clone()).prop_map(|(r, m, args)| {
                let r = if prec(&r) < 7 { paren(r) } else { r };
                e(ExprKind::Method {
                    recv: Box::new(r),
                    method: m,
                    args,
                })
            }),
            (name(), args).prop_map(|(callee, args)| e(ExprKind::Call { callee, args })),
            prop::collection::vec(inner.clone(), 2..4).prop_map(|es| e(ExprKind::Tuple(es))),
            inner.prop_map(paren),
        ]
    })
}

fn ty() -> impl Strategy<Value = TypeExpr> {
    let named = prop::sample::select(vec!["bool", "int", "real", "pos", "pose", "duration"])
        .prop_map(|n| TypeExpr {
            kind: TypeExprKind::Named(id(n)),
            span: sp(),
        });
    named.prop_recursive(2, 4, 1, |inner| {
        prop_oneof![
            inner.clone().prop_map(|t| TypeExpr {
                kind: TypeExprKind::Option(Box::new(t)),
                span: sp(),
            }),
            (inner, 0u32..20).prop_map(|(t, capacity)| TypeExpr {
                kind: TypeExprKind::Stack {
                    elem: Box::new(t),
                    capacity,
                    capacity_span: sp(),
                },
                span: sp(),
            }),
        ]
    })
}

fn st(kind: StmtKind) -> Stmt {
    Stmt { kind, span: sp() }
}
fn block(stmts: Vec<Stmt>) -> Block {
    Block { stmts, span: sp() }
}

/// A call that can stand as a statement: its receiver never starts with `(` (S-8).
fn call_expr() -> impl Strategy<Value = Expr> {
    let args = || prop::collection::vec(expr(), 0..3);
    prop_oneof![
        (name(), args()).prop_map(|(callee, args)| e(ExprKind::Call { callee, args })),
        (name(), name(), args()).prop_map(|(r, m, args)| e(ExprKind::Method {
            recv: Box::new(e(ExprKind::Name(r))),
            method: m,
            args,
        })),
    ]
}

fn simple_stmt() -> impl Strategy<Value = Stmt> {
    prop_oneof![
        (name(), prop::option::of(ty()), expr()).prop_map(|(name, ty, value)| st(StmtKind::Let {
            name,
            ty,
            value
        })),
        (name(), expr()).prop_map(|(target, value)| st(StmtKind::Assign { target, value })),
        call_expr().prop_map(|c| st(StmtKind::Expr(c))),
        ((name(), prop::collection::vec(expr(), 0..3)), expr()).prop_map(
            |((callee, args), duration)| st(StmtKind::For {
                call: e(ExprKind::Call { callee, args }),
                duration
            })
        ),
        expr().prop_map(|x| st(StmtKind::Wait(x))),
        expr().prop_map(|x| st(StmtKind::WaitUntil(x))),
        name().prop_map(|n| st(StmtKind::Goto(n))),
    ]
}

fn stmt() -> impl Strategy<Value = Stmt> {
    simple_stmt().prop_recursive(3, 12, 3, |inner| {
        let blk = prop::collection::vec(inner.clone(), 0..3).prop_map(block);
        let els = prop::option::of(prop_oneof![
            blk.clone().prop_map(Else::Block),
            (expr(), blk.clone()).prop_map(|(cond, then)| Else::If(st(StmtKind::If {
                cond,
                then,
                els: None
            }))),
        ]);
        prop_oneof![
            (expr(), blk.clone(), els.clone()).prop_map(|(cond, then, els)| st(StmtKind::If {
                cond,
                then,
                els: els.map(Box::new)
            })),
            (name(), expr(), blk.clone(), els).prop_map(|(name, value, then, els)| st(
                StmtKind::IfLet {
                    name,
                    value,
                    then,
                    els: els.map(Box::new)
                }
            )),
            blk.clone().prop_map(|b| st(StmtKind::Loop(b))),
            (expr(), blk.clone()).prop_map(|(count, body)| st(StmtKind::Repeat { count, body })),
            (prop::collection::vec(name(), 1..3), blk)
                .prop_map(|(resources, body)| st(StmtKind::Lock { resources, body })),
        ]
    })
}

fn trigger() -> impl Strategy<Value = Trigger> {
    prop_oneof![
        expr().prop_map(TriggerKind::When),
        (expr(), prop::option::of(expr()))
            .prop_map(|(period, when)| TriggerKind::Every { period, when }),
        expr().prop_map(TriggerKind::After),
        Just(TriggerKind::Always),
    ]
    .prop_map(|kind| Trigger { kind, span: sp() })
}

fn behavior() -> impl Strategy<Value = Behavior> {
    (
        name(),
        0u32..10,
        prop::option::of(trigger()),
        prop::option::of(expr()),
        prop::collection::vec(name(), 0..3),
        prop::collection::vec(stmt(), 0..4),
    )
        .prop_map(
            |(name, priority, trigger, deadline, preserves, stmts)| Behavior {
                name,
                priority,
                priority_span: sp(),
                trigger,
                deadline,
                preserves,
                body: block(stmts),
                span: sp(),
            },
        )
}

fn formal() -> impl Strategy<Value = FormalParam> {
    (name(), ty()).prop_map(|(name, ty)| FormalParam {
        name,
        ty,
        span: sp(),
    })
}

fn param() -> impl Strategy<Value = ParamDecl> {
    (name(), ty(), expr()).prop_map(|(name, ty, default)| ParamDecl {
        name,
        ty,
        default,
        span: sp(),
    })
}

fn platform_member() -> impl Strategy<Value = PlatformMember> {
    prop_oneof![
        (name(), ty()).prop_map(|(name, ty)| PlatformMember::Sensor(SensorDecl {
            name,
            ty,
            span: sp()
        })),
        (name(), prop::collection::vec(formal(), 0..3)).prop_map(|(name, params)| {
            PlatformMember::Actuator(ActuatorDecl {
                name,
                params,
                span: sp(),
            })
        }),
        (name(), any::<bool>(), prop::option::of(expr())).prop_map(|(name, stateful, restore)| {
            PlatformMember::Device(DeviceDecl {
                name,
                stateful,
                restore,
                span: sp(),
            })
        }),
        param().prop_map(PlatformMember::Param),
        (
            name(),
            prop::collection::vec(formal(), 0..3),
            prop::option::of(ty()),
            prop::collection::vec(name(), 0..3),
            prop::option::of(expr()),
            any::<bool>()
        )
            .prop_map(
                |(name, params, ret, uses, takes, atomic)| PlatformMember::Op(OpDecl {
                    name,
                    params,
                    ret,
                    uses,
                    takes,
                    atomic,
                    span: sp(),
                })
            ),
    ]
}

fn program_member() -> impl Strategy<Value = ProgramMember> {
    prop_oneof![
        param().prop_map(ProgramMember::Param),
        (name(), ty(), prop::option::of(expr())).prop_map(|(name, ty, init)| ProgramMember::Var(
            VarDecl {
                name,
                ty,
                init,
                span: sp(),
            }
        )),
        (
            name(),
            prop::sample::select(vec![Protocol::None, Protocol::Inherit, Protocol::Ceiling])
        )
            .prop_map(|(device, protocol)| ProgramMember::Resource(ResourceDecl {
                device,
                protocol,
                protocol_span: sp(),
                span: sp(),
            })),
        (
            name(),
            any::<bool>(),
            prop::collection::vec(behavior(), 0..3)
        )
            .prop_map(|(name, initial, behaviors)| {
                ProgramMember::State(StateDecl {
                    name,
                    initial,
                    behaviors,
                    span: sp(),
                })
            }),
    ]
}

fn item() -> impl Strategy<Value = Item> {
    prop_oneof![
        "[a-z][a-z0-9_/]{0,8}(\\.mbl)?".prop_map(|path| Item::Import(Import {
            path,
            path_span: sp(),
            span: sp(),
        })),
        (name(), prop::collection::vec(platform_member(), 0..5)).prop_map(|(name, members)| {
            Item::Platform(Platform {
                name,
                members,
                span: sp(),
            })
        }),
        (
            name(),
            name(),
            prop::collection::vec(program_member(), 0..5)
        )
            .prop_map(|(name, platform, members)| {
                Item::Program(Program {
                    name,
                    platform,
                    members,
                    span: sp(),
                })
            }),
    ]
}

fn file() -> impl Strategy<Value = File> {
    prop::collection::vec(item(), 0..4).prop_map(|items| File {
        items,
        comments: Vec::new(),
        blank_lines: Vec::new(),
        span: sp(),
    })
}

/// Why printing `f` with `print` fails the round trip, or `None` if it passes: the text must
/// parse without errors to `f` again (modulo spans and ids), and be a fixed point of the
/// formatter. The round-trip property and the tests that prove it can fail share this check.
fn roundtrip_mismatch(f: &File, print: impl Fn(&File) -> String) -> Option<String> {
    let text = print(f);
    let mut id = 0;
    let (back, diags) = parse_file(&text, FileId(0), &mut id);
    if !diags.is_empty() {
        return Some(format!("{text}\ndoes not parse: {diags:#?}"));
    }
    if normal(&back) != normal(f) {
        return Some(format!("{text}\nparses to another AST"));
    }
    let again = format_file(&back);
    if again != text {
        return Some(format!(
            "{text}\nis not a fixed point; it formats to\n{again}"
        ));
    }
    None
}

/// A wrong printer: the canonical text with its first binary operator swapped for another
/// (so the text still parses, to a different AST).
fn swap_first_operator(f: &File) -> String {
    let text = format_file(f);
    let swaps = [
        (" + ", " - "),
        (" - ", " + "),
        (" * ", " / "),
        (" / ", " * "),
        (" and ", " or "),
        (" or ", " and "),
        (" < ", " > "),
        (" == ", " != "),
    ];
    let first = swaps
        .iter()
        .filter_map(|(from, to)| text.find(from).map(|i| (i, *from, *to)))
        .min_by_key(|x| x.0);
    match first {
        Some((i, from, to)) => format!("{}{to}{}", &text[..i], &text[i + from.len()..]),
        None => text,
    }
}

/// A wrong printer: every `Paren` is dropped before printing, as a formatter that forgot
/// parentheses would.
fn drop_parens(f: &File) -> String {
    fn strip(e: &mut Expr) {
        while let ExprKind::Paren(inner) = &mut e.kind {
            let inner = std::mem::replace(
                inner.as_mut(),
                Expr {
                    id: ExprId(0),
                    kind: ExprKind::None,
                    span: sp(),
                },
            );
            *e = inner;
        }
        match &mut e.kind {
            ExprKind::Binary { lhs, rhs, .. } => {
                strip(lhs);
                strip(rhs);
            }
            ExprKind::Unary { operand, .. } => strip(operand),
            ExprKind::Field { base, .. } => strip(base),
            ExprKind::Method { recv, args, .. } => {
                strip(recv);
                args.iter_mut().for_each(strip);
            }
            ExprKind::Call { args, .. } | ExprKind::Tuple(args) => args.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut g = f.clone();
    for item in &mut g.items {
        if let Item::Program(p) = item {
            for m in &mut p.members {
                if let ProgramMember::Var(v) = m {
                    if let Some(e) = &mut v.init {
                        strip(e);
                    }
                }
            }
        }
    }
    format_file(&g)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// S-1..S-13 as a whole: printing any AST and parsing it back gives the same AST.
    #[test]
    fn parse_of_format_is_identity(f in file()) {
        let r = roundtrip_mismatch(&f, format_file);
        prop_assert!(r.is_none(), "{}", r.unwrap_or_default());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The round-trip check bites: on every generated AST whose text has a binary operator,
    /// a printer that swaps that operator is caught.
    #[test]
    fn roundtrip_check_catches_a_swapped_operator(f in file()) {
        let good = format_file(&f);
        prop_assume!(swap_first_operator(&f) != good);
        prop_assert!(roundtrip_mismatch(&f, format_file).is_none());
        prop_assert!(roundtrip_mismatch(&f, swap_first_operator).is_some());
    }
}

/// The round-trip check bites on dropped parentheses: `(a + b) * c` printed as `a + b * c`
/// parses back to `a + (b * c)`, which the comparison reports, while the true printer passes.
#[test]
fn roundtrip_check_catches_dropped_parens() {
    let sum = binary(
        BinOp::Add,
        e(ExprKind::Name(id("a"))),
        e(ExprKind::Name(id("b"))),
    );
    let init = binary(BinOp::Mul, paren(sum), e(ExprKind::Name(id("c"))));
    let f = File {
        items: vec![Item::Program(Program {
            name: id("P"),
            platform: id("MinDART"),
            members: vec![ProgramMember::Var(VarDecl {
                name: id("x"),
                ty: TypeExpr {
                    kind: TypeExprKind::Named(id("real")),
                    span: sp(),
                },
                init: Some(init),
                span: sp(),
            })],
            span: sp(),
        })],
        comments: Vec::new(),
        blank_lines: Vec::new(),
        span: sp(),
    };
    assert!(format_file(&f).contains("(a + b) * c"));
    assert!(drop_parens(&f).contains("a + b * c"));
    assert_eq!(roundtrip_mismatch(&f, format_file), None);
    let bad = roundtrip_mismatch(&f, drop_parens);
    assert!(
        bad.as_deref().is_some_and(|m| m.contains("another AST")),
        "{bad:?}"
    );
}

fn mbl_files() -> Vec<std::path::PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut todo = vec![root.join("examples"), root.join("stdlib")];
    let mut out = Vec::new();
    while let Some(d) = todo.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for ent in rd.flatten() {
            let p = ent.path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "mbl") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn format_is_idempotent_and_keeps_the_ast_on_shipped_files() {
    let files = mbl_files();
    assert!(files.len() >= 2);
    for p in files {
        let src = std::fs::read_to_string(&p).unwrap_or_default();
        let mut id = 0;
        let (orig, diags) = parse_file(&src, FileId(0), &mut id);
        if !diags.is_empty() {
            // examples/hazards may hold programs that fail later stages, never syntax.
            panic!("{} has syntax errors: {diags:#?}", p.display());
        }
        let once = format_source(&src).unwrap_or_default();
        let twice = format_source(&once).unwrap_or_default();
        assert_eq!(once, twice, "{} not idempotent", p.display());
        let reparsed = parse(&once);
        assert_eq!(
            normal(&reparsed),
            normal(&orig),
            "{} changed meaning",
            p.display()
        );
        assert_eq!(
            reparsed.comments.len(),
            orig.comments.len(),
            "{} lost comments",
            p.display()
        );
        let texts = |f: &File| {
            f.comments
                .iter()
                .map(|c| c.text.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(texts(&reparsed), texts(&orig));
    }
}

#[test]
fn comments_stay_in_place() {
    let src = "// head\nplatform Q { // trailing the brace\n    // own line\n    sensor a: bool // after a\n\n\n    sensor b: bool\n    // last\n}\n";
    let out = format_source(src).unwrap_or_default();
    assert_eq!(
        out,
        "// head\nplatform Q {  // trailing the brace\n    // own line\n    sensor a: bool  // after a\n\n    sensor b: bool\n    // last\n}\n"
    );
}

#[test]
fn format_refuses_broken_code() {
    assert!(format_source("platform Q { sensor }").is_err());
}

/// S-15: block comments are kept verbatim by the formatter: one starting its line stays on a
/// line of its own, one after code trails that line; the result is a fixed point.
#[test]
fn s15_block_comments_stay_in_place() {
    let src = "/* header\n   block */\nplatform Q { /* after brace */\n    sensor a: bool /* after a */\n    /* own line */ sensor b: bool\n      /* indented\n   oddly */\n    sensor c: bool\n}\n";
    let out = format_source(src).unwrap_or_default();
    assert_eq!(
        out,
        "/* header\n   block */\nplatform Q {  /* after brace */\n    sensor a: bool  /* after a */\n    /* own line */\n    sensor b: bool\n    /* indented\n   oddly */\n    sensor c: bool\n}\n"
    );
    assert_eq!(format_source(&out).unwrap_or_default(), out);
    let design = "program P on MinDART {\n    initial state GrabTarget { /* ... */ }\n}\n";
    let out = format_source(design).unwrap_or_default();
    assert!(out.contains("/* ... */"), "{out}");
    assert_eq!(format_source(&out).unwrap_or_default(), out);
}
