//! Values, bit for bit (rules D-arith, D-builtin, D-random, F-2): lowering's constant folder,
//! the interpreter and the emitted firmware agree on generated expressions over mixed
//! int/real/angle operands and every builtin, with extremes (±2^31, 2^24 + 1, 1e30, ±inf,
//! NaN, 1e30 rad). See `firmware-tests/exprgen.rs` for the programs: each constant expression
//! is a param (folded) and a command argument (evaluated at run time), so the command log
//! holds `(run time, folded)` pairs.

use firmware_tests::fixtures::exprgen;
use firmware_tests::{first_log_difference, run_firmware, LogPort, PortCall};
use mindart_lang::ir::Module;
use mindart_runtime::interp::Interp;
use mindart_runtime::scripted::{Script, ScriptedPort};
use mindart_runtime::trace::NoTrace;
use proptest::prelude::*;

const DT: u32 = 100;

fn lower(src: &str) -> Result<Module, String> {
    let c = mindart_lang::pipeline::compile_str("exprs.mbl", src, &[]);
    let errors: Vec<String> = c
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    match c.module {
        Some(m) if errors.is_empty() => Ok(m),
        _ => Err(format!("{errors:?}\n{src}")),
    }
}

fn port(m: &Module) -> LogPort<ScriptedPort> {
    let script = Script {
        seed: 11,
        ..Script::default()
    };
    match ScriptedPort::new(m, &script) {
        Ok(p) => LogPort::new(p),
        Err(e) => panic!("{e:?}"),
    }
}

fn interp_log(m: &Module, until: u32) -> Vec<PortCall> {
    let mut p = port(m);
    let mut it = Interp::new(m);
    let mut now = 0;
    while now < until {
        p.log.push(PortCall::Tick(now));
        p.inner.set_time(now);
        it.tick(&mut p, now, DT, &mut NoTrace);
        now += DT;
    }
    p.log
}

/// The commands of the first tick's expression pairs: `(run time, folded)` per expression.
fn pairs(log: &[PortCall], n: usize) -> Vec<(String, String)> {
    let cmds: Vec<String> = log
        .iter()
        .filter(|c| matches!(c, PortCall::Command(..)))
        .map(PortCall::key)
        .collect();
    let first = cmds.get(..2 * n).unwrap_or(&[]);
    first
        .chunks(2)
        .map(|c| (c[0].clone(), c.get(1).cloned().unwrap_or_default()))
        .collect()
}

fn assert_folding_matches(log: &[PortCall], n: usize, src: &str) {
    let ps = pairs(log, n);
    assert_eq!(ps.len(), n, "{src}");
    for (k, (run, folded)) in ps.iter().enumerate() {
        assert_eq!(run, folded, "expression e{k}: run time vs folded\n{src}");
    }
}

/// The fixed-seed programs emitted at build time: the firmware's whole port log equals the
/// interpreter's, and both equal the folder's values.
#[test]
fn d_arith_folding_interpreter_and_firmware_agree_bit_for_bit() {
    for &(seed, n) in exprgen::EXPR_PROGRAMS {
        let (src, _) = exprgen::program(seed, n);
        let m = match lower(&src) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        let want = interp_log(&m, 500);
        assert_folding_matches(&want, n, &src);
        assert!(want.iter().any(|c| matches!(c, PortCall::Random(_))));
        let mut p = port(&m);
        let got = run_firmware(&format!("exprs_{seed}"), &mut p, 500, DT, &mut |p, now| {
            p.log.push(PortCall::Tick(now));
            p.inner.set_time(now);
        });
        assert!(got.is_some(), "exprs_{seed} was not emitted");
        if let Some(d) = first_log_difference(&want, &p.log) {
            panic!("exprs_{seed}: {d}");
        }
    }
}

/// The issue-10 regressions as the interpreter and firmware run them (the six commands after
/// the expression pairs): `r / 2` with r = 2.5, mixed `min`/`clamp` over 2, `random`
/// over a mixed bound is a real, `1 == 1.0`, and `bearing` of 1e30 rad ends in range.
#[test]
fn d_builtin_issue_10_regressions_in_both() {
    use mindart_lang::ir::Value;
    let (src, _) = exprgen::program(1, 1);
    let m = match lower(&src) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let log = interp_log(&m, 100);
    let args: Vec<Vec<Value>> = log
        .iter()
        .filter_map(|c| match c {
            PortCall::Command(_, a) => Some(a.clone()),
            _ => None,
        })
        .skip(2)
        .collect();
    assert_eq!(args[0], [Value::Num(1.25)]);
    assert_eq!(args[1], [Value::Num(0.5)]);
    assert_eq!(args[2], [Value::Num(1.5)]);
    assert!(matches!(args[3][..], [Value::Num(x)] if (1.0..5.0).contains(&x)));
    assert_eq!(args[4], [Value::Bool(true)]);
    assert!(
        matches!(args[5][..], [Value::Num(a)] if a > -std::f32::consts::PI && a <= std::f32::consts::PI)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Any generated program: every folded param equals the same expression evaluated by the
    /// interpreter at run time, bit for bit.
    #[test]
    fn d_arith_folding_equals_the_interpreter(seed in 100u64..1_000_000) {
        let (src, _) = exprgen::program(seed, 24);
        let m = match lower(&src) {
            Ok(m) => m,
            Err(e) => return Err(TestCaseError::fail(e)),
        };
        let log = interp_log(&m, 100);
        let ps = pairs(&log, 24);
        prop_assert_eq!(ps.len(), 24);
        for (k, (run, folded)) in ps.iter().enumerate() {
            prop_assert_eq!(run, folded, "e{}\n{}", k, src);
        }
    }
}
