//! Rule F-7 (no reachable panics): the emitted firmware of every program, wrapped in a
//! `#![no_std] #![no_main]` binary whose `#[panic_handler]` calls an `extern "C"` function that
//! is defined nowhere, links in release for `thumbv7em-none-eabihf` (Cortex-M4F) and
//! `thumbv6m-none-eabi` (Cortex-M0). The linker drops every function nothing reaches
//! (`--gc-sections`), so the undefined symbol is only asked for, and the link only fails, when
//! some path from `tick` can reach a panic: a bounds check, an `unwrap`, a division by zero.
//!
//! The board (`adapter::probe_board`) answers every sensor, op and device with a value read
//! through `black_box`, the params and the whole `Program` go through `black_box` before each
//! tick, and time advances by an opaque amount: the optimizer may assume nothing about the
//! program's state, so "no panic" holds for every state, not only the reachable ones.
//!
//! The same build measures `.text` of the forager alone (rule F-3's companion figure, reported
//! in `docs/firmware.md`). Needs the two rustup targets: the test installs them if missing and
//! says loudly that it skipped when it cannot. The harness, the link and the measurements are
//! `mindart-measure`'s, the code `mindartc build --measure` runs.

use mindart_measure::{
    elf_path, ensure_targets, link, text_size, tick_stack, write, write_harness, Linked, TARGETS,
};
use std::path::PathBuf;

/// The forager's firmware as measured here, per target: (`.text` bytes, tick stack bound
/// bytes), the figures `docs/firmware.md` quotes; the test fails when a measurement is more
/// than a quarter off, so they stay current.
const FORAGER_MEASURED: [(&str, u32, u32); 2] = [
    ("thumbv7em-none-eabihf", 23930, 280),
    ("thumbv6m-none-eabi", 23872, 484),
];

fn linked(name: &str) -> Linked {
    Linked {
        ident: name.to_string(),
        package: format!("{name}-firmware"),
        crate_dir: firmware_tests::crate_dir(name),
        board: firmware_tests::probe_board_file(name),
    }
}

#[test]
fn f7_firmware_links_with_a_panic_handler_that_must_not_be_reachable() {
    if let Err(why) = ensure_targets(&TARGETS) {
        eprintln!("\n*** SKIPPED f7 no-panic link test: {why} ***\n");
        return;
    }
    let names: Vec<&str> = firmware_tests::PROGRAMS.iter().map(|(n, _)| *n).collect();
    assert!(names.contains(&"ex_forager"), "{names:?}");
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-panic-link");
    let root = tmp.join("harness");
    let programs: Vec<Linked> = names.iter().map(|n| linked(n)).collect();
    let forager = linked("ex_forager");
    write_harness(
        &root,
        &programs,
        &[
            ("forager", vec![&forager]),
            ("all", programs.iter().collect()),
        ],
    )
    .unwrap_or_else(|e| panic!("harness: {e}"));
    let mut sizes = Vec::new();
    for target in TARGETS {
        let out = link(&root, &tmp.join("target"), target).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            !out.reached_panic,
            "a panic is reachable in the firmware for {target}:\n{}",
            out.output
        );
        assert!(out.ok, "link for {target} failed:\n{}", out.output);
        let elf = elf_path(&tmp.join("target"), target, "forager");
        let text_size = text_size(&elf).ok();
        assert!(
            matches!(text_size, Some(n) if n > 1000),
            "no .text in {}: {text_size:?}",
            elf.display()
        );
        let stack = tick_stack(&elf, &forager.tick_symbol(), true)
            .unwrap_or_else(|e| panic!("no stack bound for the forager's tick on {target}: {e}"));
        match stack {
            None => eprintln!("\n*** SKIPPED the stack bound for {target}: no llvm-objdump (rustup component add llvm-tools failed) ***\n"),
            Some(bound) => assert!(bound >= 16, "the tick's frame was not found on {target}: {bound}"),
        }
        sizes.push((target, text_size.unwrap_or(0), stack));
    }
    for (target, text, stack) in &sizes {
        eprintln!(
            "forager firmware on {target}: .text {text} bytes (the whole binary, release), tick stack <= {} bytes",
            stack.map_or("(not measured)".to_string(), |s| s.to_string())
        );
        assert!(*text < 64 * 1024, "{target}: .text {text}");
        assert!(stack.unwrap_or(0) < 4096, "{target}: stack {stack:?}");
        // F-3: the estimate `mindartc build` prints without `--measure` is within a quarter.
        if *target == "thumbv7em-none-eabihf" {
            let instructions = forager_instructions();
            let est = mindart_measure::text_estimate(instructions);
            assert!(
                est * 4 >= *text as u64 * 3 && est * 4 <= *text as u64 * 5,
                "estimate {est} for {instructions} instructions, measured {text}"
            );
        }
        // The figures docs/firmware.md quotes must still be about right.
        let &(_, text_bytes, tick_stack_bytes) = FORAGER_MEASURED
            .iter()
            .find(|m| m.0 == *target)
            .unwrap_or_else(|| panic!("no recorded figures for {target}"));
        let near = |got: u64, want: u32| got * 4 >= want as u64 * 3 && got * 4 <= want as u64 * 5;
        assert!(
            near(*text as u64, text_bytes),
            "{target}: .text is {text} bytes, FORAGER_MEASURED says {text_bytes}: update it and docs/firmware.md"
        );
        if let Some(st) = stack {
            assert!(
                near(*st, tick_stack_bytes),
                "{target}: tick stack bound is {st} bytes, FORAGER_MEASURED says {tick_stack_bytes}: update it and docs/firmware.md"
            );
        }
    }
}

/// The test's own check of its premise: the same harness with a reachable bounds check does
/// not link, so a passing link means something.
#[test]
fn f7_the_link_test_catches_a_reachable_panic() {
    if let Err(why) = ensure_targets(&TARGETS) {
        eprintln!("\n*** SKIPPED f7 panic-detection premise test: {why} ***\n");
        return;
    }
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-panic-premise");
    let root = tmp.join("harness");
    let w = |path: PathBuf, text: &str| write(&path, text).unwrap_or_else(|e| panic!("{e}"));
    w(
        root.join("Cargo.toml"),
        "[package]\nname = \"premise\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[[bin]]\nname = \"premise\"\npath = \"src/main.rs\"\ntest = false\nbench = false\n\n[profile.release]\npanic = \"abort\"\n\n[workspace]\n",
    );
    w(
        root.join("src/common.rs"),
        &mindart_measure::common_module(),
    );
    w(
        root.join("src/main.rs"),
        "#![no_std]\n#![no_main]\nmod common;\nstatic TABLE: [u8; 4] = [1, 2, 3, 4];\n#[no_mangle]\npub extern \"C\" fn _start() -> ! {\n    loop {\n        common::sink(TABLE[common::word() as usize]);\n    }\n}\n",
    );
    // Without `-D warnings`: the premise program leaves parts of the common module unused.
    let out = mindart_measure::link_with(&root, &tmp.join("target"), TARGETS[1], "")
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(!out.ok, "a reachable bounds check linked");
    assert!(
        out.reached_panic,
        "failed for another reason:\n{}",
        out.output
    );
}

/// IR instructions of the forager, the estimate's input.
fn forager_instructions() -> usize {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    let (module, _) = firmware_tests::fixtures::load(&firmware_tests::fixtures::Origin::File(path))
        .expect("the forager checks clean");
    module
        .states
        .iter()
        .flat_map(|s| &s.behaviors)
        .map(|b| b.code.len())
        .sum()
}
