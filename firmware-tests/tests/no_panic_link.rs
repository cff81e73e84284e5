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
//! says loudly that it skipped when it cannot.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

const TARGETS: [&str; 2] = ["thumbv7em-none-eabihf", "thumbv6m-none-eabi"];

/// The symbol the panic handler calls; nothing defines it.
const TRAP: &str = "mindartc_firmware_reached_a_panic";

fn installed_targets() -> Vec<String> {
    Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default()
}

/// Install the targets that are missing; the reason when that is impossible.
fn ensure_targets() -> Result<(), String> {
    let have = installed_targets();
    let missing: Vec<&str> = TARGETS
        .iter()
        .copied()
        .filter(|t| !have.iter().any(|h| h == t))
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let out = Command::new("rustup")
        .args(["target", "add"])
        .args(&missing)
        .output()
        .map_err(|e| format!("cannot run rustup: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "`rustup target add {}` failed: {}",
            missing.join(" "),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(())
}

fn write(path: &Path, text: &str) {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).unwrap_or_else(|e| panic!("mkdir {}: {e}", d.display()));
    }
    // Rewrite only what changed, so cargo's fingerprints keep the nested build incremental.
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text).unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
    }
}

const COMMON: &str = r#"//! What every probe board shares: opaque answers, an opaque sink, the trapping panic handler.
use core::sync::atomic::{AtomicU32, Ordering};
use core::task::Poll;

static INPUT: AtomicU32 = AtomicU32::new(0);

/// A word the optimizer cannot predict.
pub fn word() -> u32 {
    core::hint::black_box(INPUT.load(Ordering::Relaxed))
}

/// Everything the program passes to the board is "used".
pub fn sink<T>(v: T) {
    core::hint::black_box(v);
}

pub trait Opaque {
    fn opaque() -> Self;
}
impl Opaque for () {
    fn opaque() {}
}
impl Opaque for bool {
    fn opaque() -> bool {
        word() & 1 != 0
    }
}
impl Opaque for i32 {
    fn opaque() -> i32 {
        word() as i32
    }
}
impl Opaque for u8 {
    fn opaque() -> u8 {
        word() as u8
    }
}
impl Opaque for f32 {
    fn opaque() -> f32 {
        f32::from_bits(word())
    }
}
impl<T: Opaque> Opaque for Option<T> {
    fn opaque() -> Option<T> {
        if word() & 1 != 0 { Some(T::opaque()) } else { None }
    }
}
impl<T: Opaque> Opaque for Poll<T> {
    fn opaque() -> Poll<T> {
        if word() & 1 != 0 { Poll::Ready(T::opaque()) } else { Poll::Pending }
    }
}

extern "C" {
    fn __TRAP__() -> !;
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // SAFETY: never runs; the link fails if anything can get here.
    unsafe { __TRAP__() }
}
"#;

fn program_module(name: &str) -> String {
    let board = firmware_tests::probe_board_file(name);
    format!(
        "pub mod {name} {{\n    pub use ::{name}_firmware as fw;\n    pub use crate::common::{{sink, Opaque}};\n    #[path = {board:?}]\n    pub mod board;\n\n    /// One tick, as its own function: the root of the stack bound.\n    #[inline(never)]\n    #[no_mangle]\n    pub fn mindartc_tick_{name}(program: &mut fw::Program, hal: &mut board::Board, now: u32) {{\n        program.tick(hal, now);\n    }}\n\n    /// Tick the program forever from any state, with any params, at any times.\n    pub fn run() {{\n        let mut params = fw::Params::default();\n        core::hint::black_box(&mut params);\n        let mut program = fw::Program::new(params);\n        let mut hal = board::Board;\n        let mut now: u32 = 0;\n        while crate::common::word() != 0 {{\n            core::hint::black_box(&mut program);\n            mindartc_tick_{name}(&mut program, &mut hal, now);\n            now = now.wrapping_add(crate::common::word());\n        }}\n        sink(program);\n    }}\n}}\n",
        board = board.display().to_string()
    )
}

fn binary(names: &[&str]) -> String {
    let mut s = String::from("#![no_std]\n#![no_main]\n#![deny(warnings)]\n\nmod common;\n\n");
    for n in names {
        s.push_str(&program_module(n));
    }
    s.push_str("\n#[no_mangle]\npub extern \"C\" fn _start() -> ! {\n    loop {\n        match common::word() {\n");
    for (i, n) in names.iter().enumerate() {
        let _ = writeln!(s, "            {i} => {n}::run(),");
    }
    s.push_str("            _ => {}\n        }\n    }\n}\n");
    s
}

/// The harness package: one binary with the forager alone (for its size) and one with all.
fn harness(root: &Path, names: &[&str]) {
    let mut toml = String::from(
        "[package]\nname = \"no-panic-link\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[[bin]]\nname = \"forager\"\npath = \"src/forager.rs\"\ntest = false\nbench = false\n\n[[bin]]\nname = \"all\"\npath = \"src/all.rs\"\ntest = false\nbench = false\n\n[dependencies]\n",
    );
    for n in names {
        let dir = firmware_tests::crate_dir(n);
        let _ = writeln!(
            toml,
            "{n}_firmware = {{ package = \"{n}-firmware\", path = {:?} }}",
            dir.display().to_string()
        );
    }
    toml.push_str("\n[profile.release]\npanic = \"abort\"\n\n[profile.dev]\npanic = \"abort\"\n\n[workspace]\n");
    write(&root.join("Cargo.toml"), &toml);
    write(
        &root.join("src/common.rs"),
        &COMMON.replace("__TRAP__", TRAP),
    );
    write(&root.join("src/forager.rs"), &binary(&["ex_forager"]));
    write(&root.join("src/all.rs"), &binary(names));
}

/// `.text`'s size in a 32-bit little-endian ELF file (the section header table, read by hand).
fn elf32_text_size(elf: &[u8]) -> Option<u32> {
    let u16_at = |o: usize| Some(u16::from_le_bytes(elf.get(o..o + 2)?.try_into().ok()?));
    let u32_at = |o: usize| Some(u32::from_le_bytes(elf.get(o..o + 4)?.try_into().ok()?));
    if elf.get(0..4)? != b"\x7fELF" || *elf.get(4)? != 1 || *elf.get(5)? != 1 {
        return None;
    }
    let shoff = u32_at(0x20)? as usize;
    let shentsize = u16_at(0x2e)? as usize;
    let shnum = u16_at(0x30)? as usize;
    let shstrndx = u16_at(0x32)? as usize;
    let sh = |i: usize| shoff + i * shentsize;
    let strtab = u32_at(sh(shstrndx) + 0x10)? as usize;
    (0..shnum).find_map(|i| {
        let name_off = strtab + u32_at(sh(i))? as usize;
        let name = elf.get(name_off..)?.split(|&c| c == 0).next()?;
        (name == b".text").then(|| u32_at(sh(i) + 0x14)).flatten()
    })
}

/// `llvm-objdump` of the toolchain (`rustup component add llvm-tools`), if it can be had.
fn objdump() -> Option<PathBuf> {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let text = |args: &[&str]| {
        Command::new(&rustc)
            .args(args)
            .output()
            .ok()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let sysroot = text(&["--print", "sysroot"])?;
    let host = text(&["-vV"])?
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_string))?;
    let path = Path::new(&sysroot).join(format!("lib/rustlib/{host}/bin/llvm-objdump"));
    if !path.is_file() {
        let _ = Command::new("rustup")
            .args(["component", "add", "llvm-tools"])
            .output();
    }
    path.is_file().then_some(path)
}

/// One function of a disassembly: the bytes it moves SP down by, summed over all of its
/// instructions (an upper bound on its frame), the functions it calls or jumps to, and the
/// instructions that make a static bound impossible (indirect calls, SP moved by a register).
#[derive(Default, Debug)]
struct Frame {
    bytes: u64,
    callees: Vec<String>,
    /// Functions this one jumps into part-way (a branch, not a call, to `<f+off>`): LLVM's
    /// tail merging shares a block of `f` (an epilogue, a common tail) with it. Counted like
    /// callees, except that a jump back into a function already on the path is that
    /// function's own code running in a frame the path has already counted, not recursion.
    tails: Vec<String>,
    unbounded: Vec<String>,
}

fn imm(s: &str) -> Option<u64> {
    let t = s.trim().trim_start_matches('#');
    match t.strip_prefix("0x") {
        Some(h) => u64::from_str_radix(h, 16).ok(),
        None => t.parse().ok(),
    }
}

/// Registers in a `{r4, r5, lr}` list: (count, bytes each for `d` registers).
fn reg_list_bytes(ops: &str) -> u64 {
    let inner = ops
        .split_once('{')
        .and_then(|(_, r)| r.split_once('}'))
        .map_or("", |(l, _)| l);
    inner
        .split(',')
        .map(str::trim)
        .filter(|r| !r.is_empty())
        .map(|r| if r.starts_with('d') { 8 } else { 4 })
        .sum()
}

/// Frames of every function in `llvm-objdump -d --no-show-raw-insn` output of a Thumb ELF.
fn frames(dis: &str) -> std::collections::HashMap<String, Frame> {
    let mut out = std::collections::HashMap::new();
    let mut cur: Option<(String, Frame)> = None;
    for line in dis.lines() {
        if let Some(name) = line
            .strip_suffix(">:")
            .and_then(|l| l.split_once(" <"))
            .map(|(_, n)| n.to_string())
        {
            if let Some((n, f)) = cur.take() {
                out.insert(n, f);
            }
            cur = Some((name, Frame::default()));
            continue;
        }
        let Some((me, f)) = cur.as_mut() else {
            continue;
        };
        let Some((addr, insn)) = line.split_once(':') else {
            continue;
        };
        if addr.trim().is_empty() || !addr.trim().chars().all(|c| c.is_ascii_hexdigit()) {
            continue;
        }
        let insn = insn.trim();
        let (mn, ops) = insn.split_once('\t').unwrap_or((insn, ""));
        let ops = ops.trim();
        let base = mn.split('.').next().unwrap_or(mn);
        // SP decrements.
        if matches!(base, "push" | "vpush")
            || (matches!(base, "stmdb" | "vstmdb") && ops.starts_with("sp!"))
        {
            f.bytes += reg_list_bytes(ops);
        } else if matches!(base, "sub" | "subw") && ops.starts_with("sp,") {
            let last = ops.rsplit(',').next().unwrap_or("");
            match imm(last) {
                Some(n) if last.trim().starts_with('#') => f.bytes += n,
                _ => f.unbounded.push(insn.to_string()),
            }
        } else if ops.contains("[sp, #-") && ops.ends_with("]!") {
            let n = ops
                .rsplit("#-")
                .next()
                .and_then(|t| imm(t.trim_end_matches("]!")));
            match n {
                Some(n) => f.bytes += n,
                None => f.unbounded.push(insn.to_string()),
            }
        } else if matches!(base, "mov" | "add") && ops.starts_with("sp,") && !ops.contains("r7") {
            // `mov sp, r7` / `add sp, #n` restore the frame; anything else is not understood.
            if base == "mov" {
                f.unbounded.push(insn.to_string());
            }
        }
        // Calls and jumps out of the function.
        // `mov pc, rN` and `add pc, rN` are how Thumb-1 (v6-M) ends a jump table, whose entries LLVM only ever
        // points at blocks of the same function; any other write of PC is not understood.
        let jump_table = matches!(base, "mov" | "add") && ops.starts_with("pc, r");
        if (base == "blx" && !ops.contains('<'))
            || (base == "bx" && ops != "lr")
            || (ops.starts_with("pc,") && !jump_table)
        {
            f.unbounded.push(insn.to_string());
        }
        if let Some((_, t)) = ops.split_once('<') {
            let target = t.split(['>', '+']).next().unwrap_or("").to_string();
            let part_way = t.split('>').next().is_some_and(|x| x.contains('+'));
            let is_call = matches!(base, "bl" | "blx");
            let list = if part_way && !is_call {
                &mut f.tails
            } else {
                &mut f.callees
            };
            if !target.is_empty() && target != *me && !list.contains(&target) {
                list.push(target);
            }
        }
    }
    if let Some((n, f)) = cur.take() {
        out.insert(n, f);
    }
    out
}

/// The deepest stack a call of `root` can use: its frame plus its deepest callee's, over the
/// call graph of the binary. An error for recursion, an indirect call or a dynamic SP move.
fn stack_bound(
    frames: &std::collections::HashMap<String, Frame>,
    root: &str,
    path: &mut Vec<String>,
) -> Result<u64, String> {
    if path.iter().any(|p| p == root) {
        return Err(format!("recursion: {path:?} -> {root}"));
    }
    let Some(f) = frames.get(root) else {
        // A jump to a data symbol or a local label, not a function.
        return Ok(0);
    };
    if !f.unbounded.is_empty() {
        return Err(format!("{root}: no static bound: {:?}", f.unbounded));
    }
    path.push(root.to_string());
    let mut deepest = 0;
    for c in &f.callees {
        deepest = deepest.max(stack_bound(frames, c, path)?);
    }
    for t in &f.tails {
        if !path.contains(t) {
            deepest = deepest.max(stack_bound(frames, t, path)?);
        }
    }
    path.pop();
    Ok(f.bytes + deepest)
}

#[test]
fn f7_firmware_links_with_a_panic_handler_that_must_not_be_reachable() {
    if let Err(why) = ensure_targets() {
        eprintln!("\n*** SKIPPED f7 no-panic link test: {why} ***\n");
        return;
    }
    let names: Vec<&str> = firmware_tests::PROGRAMS.iter().map(|(n, _)| *n).collect();
    assert!(names.contains(&"ex_forager"), "{names:?}");
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-panic-link");
    let root = tmp.join("harness");
    harness(&root, &names);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut sizes = Vec::new();
    for target in TARGETS {
        let out = Command::new(&cargo)
            .args([
                "build",
                "--offline",
                "--release",
                "--quiet",
                "--target",
                target,
            ])
            .current_dir(&root)
            .env("CARGO_TARGET_DIR", tmp.join("target"))
            .env("RUSTFLAGS", "-D warnings")
            .env_remove("CARGO_ENCODED_RUSTFLAGS")
            .env_remove("CARGO_BUILD_RUSTFLAGS")
            .output()
            .unwrap_or_else(|e| panic!("cannot run cargo: {e}"));
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            !text.contains(TRAP),
            "a panic is reachable in the firmware for {target}:\n{text}"
        );
        assert!(out.status.success(), "link for {target} failed:\n{text}");
        let elf = tmp.join("target").join(target).join("release/forager");
        let bytes = std::fs::read(&elf).unwrap_or_else(|e| panic!("{}: {e}", elf.display()));
        let text_size = elf32_text_size(&bytes);
        assert!(
            matches!(text_size, Some(n) if n > 1000),
            "no .text in {}: {text_size:?}",
            elf.display()
        );
        let stack = match objdump() {
            None => {
                eprintln!("\n*** SKIPPED the stack bound for {target}: no llvm-objdump (rustup component add llvm-tools failed) ***\n");
                None
            }
            Some(od) => {
                let dis = Command::new(od)
                    .args(["-d", "--no-show-raw-insn"])
                    .arg(&elf)
                    .output()
                    .unwrap_or_else(|e| panic!("llvm-objdump: {e}"));
                let dis = String::from_utf8_lossy(&dis.stdout);
                let f = frames(&dis);
                let bound = stack_bound(&f, "mindartc_tick_ex_forager", &mut Vec::new())
                    .unwrap_or_else(|e| {
                        panic!("no stack bound for the forager's tick on {target}: {e}")
                    });
                assert!(
                    f.contains_key("mindartc_tick_ex_forager") && bound >= 16,
                    "the tick's frame was not found on {target}: {bound}"
                );
                Some(bound)
            }
        };
        sizes.push((target, text_size.unwrap_or(0), stack));
    }
    for (target, text, stack) in &sizes {
        eprintln!(
            "forager firmware on {target}: .text {text} bytes (the whole binary, release), tick stack <= {} bytes",
            stack.map_or("(not measured)".to_string(), |s| s.to_string())
        );
        assert!(*text < 64 * 1024, "{target}: .text {text}");
        assert!(stack.unwrap_or(0) < 4096, "{target}: stack {stack:?}");
        // The figures `mindartc build` and docs/firmware.md quote must still be about right.
        let recorded = mindart_lang::emit::FORAGER_MEASURED
            .iter()
            .find(|m| m.target == *target)
            .unwrap_or_else(|| panic!("no recorded figures for {target}"));
        let near = |got: u64, want: u32| got * 4 >= want as u64 * 3 && got * 4 <= want as u64 * 5;
        assert!(
            near(*text as u64, recorded.text_bytes),
            "{target}: .text is {text} bytes, FORAGER_MEASURED says {}: update it and docs/firmware.md",
            recorded.text_bytes
        );
        if let Some(st) = stack {
            assert!(
                near(*st, recorded.tick_stack_bytes),
                "{target}: tick stack bound is {st} bytes, FORAGER_MEASURED says {}: update it and docs/firmware.md",
                recorded.tick_stack_bytes
            );
        }
    }
}

/// The test's own check of its premise: the same harness with a reachable bounds check does
/// not link, so a passing link means something.
#[test]
fn f7_the_link_test_catches_a_reachable_panic() {
    if let Err(why) = ensure_targets() {
        eprintln!("\n*** SKIPPED f7 panic-detection premise test: {why} ***\n");
        return;
    }
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-panic-premise");
    let root = tmp.join("harness");
    write(
        &root.join("Cargo.toml"),
        "[package]\nname = \"premise\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[[bin]]\nname = \"premise\"\npath = \"src/main.rs\"\ntest = false\nbench = false\n\n[profile.release]\npanic = \"abort\"\n\n[workspace]\n",
    );
    write(
        &root.join("src/common.rs"),
        &COMMON.replace("__TRAP__", TRAP),
    );
    write(
        &root.join("src/main.rs"),
        "#![no_std]\n#![no_main]\nmod common;\nstatic TABLE: [u8; 4] = [1, 2, 3, 4];\n#[no_mangle]\npub extern \"C\" fn _start() -> ! {\n    loop {\n        common::sink(TABLE[common::word() as usize]);\n    }\n}\n",
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .args([
            "build",
            "--offline",
            "--release",
            "--quiet",
            "--target",
            TARGETS[1],
        ])
        .current_dir(&root)
        .env("CARGO_TARGET_DIR", tmp.join("target"))
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .unwrap_or_else(|e| panic!("cannot run cargo: {e}"));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a reachable bounds check linked");
    assert!(text.contains(TRAP), "failed for another reason:\n{text}");
}
