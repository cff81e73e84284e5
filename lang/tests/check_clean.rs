//! The shipped MBL checks clean, and the checked program's side tables are complete: a type for
//! every expression and a symbol for every name use (what the IR lowering relies on).

use mindart_lang::check::{check_path, check_str, Compilation, Symbol};
use mindart_lang::diag;
use mindart_lang::syntax::ast::{self, ExprKind, StmtKind};
use mindart_lang::types::Type;
use std::path::Path;

fn render_all(c: &Compilation) -> String {
    c.diagnostics
        .iter()
        .map(|d| diag::render(d, &c.sources, false))
        .collect()
}

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

#[test]
fn stdlib_platform_checks_clean() {
    let c = check_path(&root().join("stdlib/mindart.mbl")).unwrap();
    assert!(c.diagnostics.is_empty(), "{}", render_all(&c));
    let p = c.checked.unwrap();
    assert_eq!(p.platform.name.name, "MinDART");
    assert!(p.program.is_none());
}

#[test]
fn forager_checks_clean() {
    let c = check_path(&root().join("examples/forager.mbl")).unwrap();
    assert!(c.diagnostics.is_empty(), "{}", render_all(&c));
    let p = c.checked.unwrap();
    assert_eq!(p.program.as_ref().unwrap().name.name, "Forager");
    assert_eq!(c.files.len(), 2, "the forager and the embedded stdlib");
    assert_eq!(
        c.sources.get(c.files[1].span.file).name,
        "<stdlib>/mindart.mbl"
    );
}

fn walk_expr<'a>(e: &'a ast::Expr, out: &mut Vec<&'a ast::Expr>) {
    out.push(e);
    match &e.kind {
        ExprKind::Tuple(xs) => xs.iter().for_each(|x| walk_expr(x, out)),
        ExprKind::Paren(x) => walk_expr(x, out),
        ExprKind::Field { base, .. } => walk_expr(base, out),
        ExprKind::Unary { operand, .. } => walk_expr(operand, out),
        ExprKind::Binary { lhs, rhs, .. } => {
            walk_expr(lhs, out);
            walk_expr(rhs, out);
        }
        ExprKind::Call { args, .. } => args.iter().for_each(|x| walk_expr(x, out)),
        ExprKind::Method { recv, args, .. } => {
            walk_expr(recv, out);
            args.iter().for_each(|x| walk_expr(x, out));
        }
        _ => {}
    }
}

fn walk_block<'a>(b: &'a ast::Block, out: &mut Vec<&'a ast::Expr>) {
    for s in &b.stmts {
        walk_stmt(s, out);
    }
}

fn walk_stmt<'a>(s: &'a ast::Stmt, out: &mut Vec<&'a ast::Expr>) {
    match &s.kind {
        StmtKind::Let { value, .. } | StmtKind::Assign { value, .. } => walk_expr(value, out),
        StmtKind::Expr(e) | StmtKind::Wait(e) | StmtKind::WaitUntil(e) => walk_expr(e, out),
        StmtKind::For { call, duration } => {
            walk_expr(call, out);
            walk_expr(duration, out);
        }
        StmtKind::If {
            cond: value,
            then,
            els,
        }
        | StmtKind::IfLet {
            value, then, els, ..
        } => {
            walk_expr(value, out);
            walk_block(then, out);
            match els.as_deref() {
                Some(ast::Else::Block(b)) => walk_block(b, out),
                Some(ast::Else::If(s)) => walk_stmt(s, out),
                None => {}
            }
        }
        StmtKind::Loop(b) => walk_block(b, out),
        StmtKind::Repeat { count, body } => {
            walk_expr(count, out);
            walk_block(body, out);
        }
        StmtKind::Lock { body, .. } => walk_block(body, out),
        StmtKind::Goto(_) => {}
    }
}

/// Every expression of the platform and program, including defaults, `takes`, `restore`,
/// deadlines and triggers.
fn all_exprs(p: &mindart_lang::check::CheckedProgram) -> Vec<&ast::Expr> {
    let mut out = Vec::new();
    for m in &p.platform.members {
        match m {
            ast::PlatformMember::Param(q) => walk_expr(&q.default, &mut out),
            ast::PlatformMember::Device(d) => d.restore.iter().for_each(|e| walk_expr(e, &mut out)),
            ast::PlatformMember::Op(o) => o.takes.iter().for_each(|e| walk_expr(e, &mut out)),
            _ => {}
        }
    }
    let Some(prog) = &p.program else { return out };
    for m in &prog.members {
        match m {
            ast::ProgramMember::Param(q) => walk_expr(&q.default, &mut out),
            ast::ProgramMember::Var(v) => v.init.iter().for_each(|e| walk_expr(e, &mut out)),
            ast::ProgramMember::State(s) => {
                for b in &s.behaviors {
                    match b.trigger.as_ref().map(|t| &t.kind) {
                        Some(ast::TriggerKind::When(e)) => walk_expr(e, &mut out),
                        Some(ast::TriggerKind::Every { period, when }) => {
                            walk_expr(period, &mut out);
                            when.iter().for_each(|e| walk_expr(e, &mut out));
                        }
                        _ => {}
                    }
                    b.deadline.iter().for_each(|e| walk_expr(e, &mut out));
                    walk_block(&b.body, &mut out);
                }
            }
            ast::ProgramMember::Resource(_) => {}
        }
    }
    out
}

#[test]
fn forager_every_expression_has_a_final_type_and_every_name_a_symbol() {
    let c = check_path(&root().join("examples/forager.mbl")).unwrap();
    let p = c.checked.expect("forager checks");
    let exprs = all_exprs(&p);
    assert!(exprs.len() > 100, "walked {} expressions", exprs.len());
    for e in &exprs {
        let t = p.types.get(&e.id);
        assert!(
            matches!(t, Some(t) if *t != Type::Error),
            "no type for `{}`",
            c.sources.snippet(e.span)
        );
        if let ExprKind::Name(id) = &e.kind {
            assert!(p.symbol(id).is_some(), "no symbol for `{}`", id.name);
        }
        if let ExprKind::Call { callee, .. } = &e.kind {
            assert!(
                p.symbol(callee).is_some(),
                "no symbol for `{}`",
                callee.name
            );
        }
    }
}

#[test]
fn t3_int_literal_where_real_expected_keeps_type_int() {
    let src = "import \"mindart\"\nprogram P on MinDART {\n    initial state S {\n        behavior B priority 1 always {\n            drive(0, 0.5)\n        }\n    }\n}\n";
    let c = check_str("t.mbl", src);
    let p = c.checked.expect("checks");
    let exprs = all_exprs(&p);
    let zero = exprs
        .iter()
        .find(|e| matches!(e.kind, ExprKind::Int(0)))
        .unwrap();
    assert_eq!(p.type_of(zero), &Type::Int);
    let half = exprs
        .iter()
        .find(|e| matches!(e.kind, ExprKind::Real(_)))
        .unwrap();
    assert_eq!(p.type_of(half), &Type::Real);
    let call = exprs
        .iter()
        .find(|e| matches!(e.kind, ExprKind::Call { .. }))
        .unwrap();
    assert_eq!(p.type_of(call), &Type::Unit);
}

#[test]
fn symbols_are_declaration_order_per_kind() {
    let c = check_path(&root().join("examples/forager.mbl")).unwrap();
    let p = c.checked.expect("forager checks");
    let mut by_name = std::collections::HashMap::new();
    for (span, sym) in &p.names {
        by_name.insert(c.sources.snippet(*span).to_string(), *sym);
    }
    // Platform: ir_front is the first sensor, drive the first actuator, turret the second
    // device, localize the first op; program: home the first param, seen the first var.
    assert_eq!(by_name["ir_front"], Symbol::Sensor(0));
    assert_eq!(by_name["drive"], Symbol::Actuator(0));
    assert_eq!(by_name["turret"], Symbol::Device(1));
    assert_eq!(by_name["localize"], Symbol::Op(0));
    assert_eq!(by_name["localize_time"], Symbol::PlatformParam(0));
    assert_eq!(by_name["home"], Symbol::ProgramParam(0));
    assert_eq!(by_name["seen"], Symbol::Var(0));
    assert_eq!(by_name["fix"], Symbol::Var(1));
    assert_eq!(by_name["ReturnTarget"], Symbol::State(2));
    assert!(matches!(by_name["empty"], Symbol::StackMethod(_)));
    assert!(matches!(by_name["bearing"], Symbol::Builtin(_)));
}

#[test]
fn t19_locals_are_numbered_per_behavior_in_source_order() {
    let src = "import \"mindart\"\nprogram P on MinDART {\n    var fix: option<pose> = none\n    initial state S {\n        behavior B priority 1 always {\n            let a = 1\n            if let p = fix {\n                let b = p.x\n            }\n            if let p = fix {\n                wait 1s\n            }\n        }\n    }\n}\n";
    let c = check_str("t.mbl", src);
    assert!(c.diagnostics.is_empty(), "{}", render_all(&c));
    let p = c.checked.expect("checks");
    let locals = &p.behaviors[&(0, 0)].locals;
    let names: Vec<(&str, String)> = locals
        .iter()
        .map(|l| (l.name.as_str(), l.ty.to_string()))
        .collect();
    assert_eq!(
        names,
        vec![
            ("a", "int".into()),
            ("p", "pose".into()),
            ("b", "length".into()),
            ("p", "pose".into())
        ]
    );
    // The binding site of each local is in `names` too.
    for (i, l) in locals.iter().enumerate() {
        assert_eq!(p.names.get(&l.span), Some(&Symbol::Local(i)));
    }
}

#[test]
fn t3_pose_fits_where_pos_is_expected() {
    let src = "import \"mindart\"\nprogram P on MinDART {\n    var seen: stack<pos, 3>\n    var fix: option<pose> = none\n    initial state S {\n        behavior B priority 1 always {\n            if let p = fix {\n                seen.push(p)\n                let d = distance(p, seen.top())\n            }\n        }\n    }\n}\n";
    let c = check_str("t.mbl", src);
    assert!(c.diagnostics.is_empty(), "{}", render_all(&c));
}
