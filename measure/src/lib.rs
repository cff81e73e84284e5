//! Measuring emitted firmware (rule F-3's companions, F-7): links emitted crates into a
//! `#![no_std] #![no_main]` binary for a Cortex-M target, with a panic handler that calls a
//! symbol defined nowhere (so a reachable panic fails the link), and reads from the linked
//! ELF its `.text` size and a static bound on the stack one `tick` uses (the call graph of
//! `llvm-objdump`'s disassembly).
//!
//! Shared by `mindartc build --measure` and `firmware-tests/tests/no_panic_link.rs`, so the
//! figure the CLI reports is the one the test pins. Owns only process and file plumbing over
//! crates the emitter already wrote; knows nothing of MBL.

#![forbid(unsafe_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The targets the firmware is linked for: Cortex-M4F and Cortex-M0.
pub const TARGETS: [&str; 2] = ["thumbv7em-none-eabihf", "thumbv6m-none-eabi"];

/// An estimate of the `.text` of a program linked as [`binary`] links it for
/// `thumbv7em-none-eabihf` (release), from the number of its IR instructions, for when it is
/// not measured: the kernel and the board's stubs (about 3.6 KiB) plus about 132 B per
/// instruction (one `match` arm each). Calibrated on the examples on the MinDART platform
/// (10 to 154 instructions: within 7 % of the measured figures); a platform with many more
/// members, or another target, moves it.
pub fn text_estimate(instructions: usize) -> u64 {
    3_650 + 132 * instructions as u64
}

/// The symbol the panic handler calls; nothing defines it.
pub const TRAP: &str = "mindartc_firmware_reached_a_panic";

/// The rustup targets installed (empty when rustup cannot be run).
pub fn installed_targets() -> Vec<String> {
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

/// Whether `target` is installed.
pub fn target_installed(target: &str) -> bool {
    installed_targets().iter().any(|t| t == target)
}

/// Install the targets of `targets` that are missing; the reason when that is impossible.
pub fn ensure_targets(targets: &[&str]) -> Result<(), String> {
    let have = installed_targets();
    let missing: Vec<&str> = targets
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

/// Write `text` to `path` (creating its directory), only when it changed, so cargo's
/// fingerprints keep a nested build incremental.
pub fn write(path: &Path, text: &str) -> Result<(), String> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| format!("mkdir {}: {e}", d.display()))?;
    }
    if std::fs::read_to_string(path).ok().as_deref() != Some(text) {
        std::fs::write(path, text).map_err(|e| format!("write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// What every probe board shares: opaque answers, an opaque sink, the trapping panic handler
/// (`__TRAP__` stands for [`TRAP`]; see [`common_module`]).
pub const COMMON: &str = r#"//! What every probe board shares: opaque answers, an opaque sink, the trapping panic handler.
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
impl<T: Opaque> Opaque for Result<T, ()> {
    fn opaque() -> Result<T, ()> {
        if word() & 4 != 0 { Ok(T::opaque()) } else { Err(()) }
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

/// [`COMMON`] with the trap symbol filled in: the harness' `src/common.rs`.
pub fn common_module() -> String {
    COMMON.replace("__TRAP__", TRAP)
}

/// One emitted program in a harness: `ident` names its module (a Rust identifier), `package`
/// its crate's package name, `crate_dir` where the crate is, `board` its probe board file
/// (`mindart_lang::emit::adapter::probe_board`: a `Hal` answering with opaque values).
#[derive(Clone, Debug)]
pub struct Linked {
    pub ident: String,
    pub package: String,
    pub crate_dir: PathBuf,
    pub board: PathBuf,
}

impl Linked {
    /// The symbol of its tick function in the harness, the root of the stack bound.
    pub fn tick_symbol(&self) -> String {
        format!("mindartc_tick_{}", self.ident)
    }
}

fn program_module(p: &Linked) -> String {
    let name = &p.ident;
    format!(
        "pub mod {name} {{\n    pub use ::{name}_firmware as fw;\n    pub use crate::common::{{sink, Opaque}};\n    #[path = {board:?}]\n    pub mod board;\n\n    /// One tick, as its own function: the root of the stack bound.\n    #[inline(never)]\n    #[no_mangle]\n    pub fn mindartc_tick_{name}(program: &mut fw::Program, hal: &mut board::Board, now: u32) {{\n        program.tick(hal, now);\n    }}\n\n    /// Tick the program forever from any state, with any params, at any times.\n    pub fn run() {{\n        let mut params = fw::Params::default();\n        core::hint::black_box(&mut params);\n        let mut program = fw::Program::new(params);\n        let mut hal = board::Board;\n        let mut now: u32 = 0;\n        while crate::common::word() != 0 {{\n            core::hint::black_box(&mut program);\n            mindartc_tick_{name}(&mut program, &mut hal, now);\n            now = now.wrapping_add(crate::common::word());\n        }}\n        sink(program);\n    }}\n}}\n",
        board = p.board.display().to_string()
    )
}

/// The source of one harness binary that runs `programs`, chosen by an opaque word.
pub fn binary(programs: &[&Linked]) -> String {
    let mut s = String::from("#![no_std]\n#![no_main]\n#![deny(warnings)]\n\nmod common;\n\n");
    for p in programs {
        s.push_str(&program_module(p));
    }
    s.push_str("\n#[no_mangle]\npub extern \"C\" fn _start() -> ! {\n    loop {\n        match common::word() {\n");
    for (i, p) in programs.iter().enumerate() {
        let _ = writeln!(s, "            {i} => {}::run(),", p.ident);
    }
    s.push_str("            _ => {}\n        }\n    }\n}\n");
    s
}

/// Write a harness package at `root`: one binary per `(name, programs)` of `bins`, the
/// package depending on the crates of `programs`.
pub fn write_harness(
    root: &Path,
    programs: &[Linked],
    bins: &[(&str, Vec<&Linked>)],
) -> Result<(), String> {
    let mut toml = String::from(
        "[package]\nname = \"no-panic-link\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n",
    );
    for (name, _) in bins {
        let _ = write!(
            toml,
            "[[bin]]\nname = \"{name}\"\npath = \"src/{name}.rs\"\ntest = false\nbench = false\n\n"
        );
    }
    toml.push_str("[dependencies]\n");
    for p in programs {
        let _ = writeln!(
            toml,
            "{}_firmware = {{ package = \"{}\", path = {:?} }}",
            p.ident,
            p.package,
            p.crate_dir.display().to_string()
        );
    }
    toml.push_str("\n[profile.release]\npanic = \"abort\"\n\n[profile.dev]\npanic = \"abort\"\n\n[workspace]\n");
    write(&root.join("Cargo.toml"), &toml)?;
    write(&root.join("src/common.rs"), &common_module())?;
    for (name, progs) in bins {
        write(&root.join(format!("src/{name}.rs")), &binary(progs))?;
    }
    Ok(())
}

/// How a link went: whether it succeeded, cargo's output, and whether the output names the
/// trap (a reachable panic).
#[derive(Debug)]
pub struct Link {
    pub ok: bool,
    pub output: String,
    pub reached_panic: bool,
}

/// `cargo build --offline --release --target T` of the harness at `root`, with `-D warnings`,
/// into `target_dir`.
pub fn link(root: &Path, target_dir: &Path, target: &str) -> Result<Link, String> {
    link_with(root, target_dir, target, "-D warnings")
}

/// [`link`] with `rustflags` instead of `-D warnings`.
pub fn link_with(
    root: &Path,
    target_dir: &Path,
    target: &str,
    rustflags: &str,
) -> Result<Link, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .args([
            "build",
            "--offline",
            "--release",
            "--quiet",
            "--target",
            target,
        ])
        .current_dir(root)
        .env("CARGO_TARGET_DIR", target_dir)
        .env("RUSTFLAGS", rustflags)
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_RUSTFLAGS")
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    let output = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    Ok(Link {
        ok: out.status.success(),
        reached_panic: output.contains(TRAP),
        output,
    })
}

/// Where [`link`] put binary `bin` for `target`.
pub fn elf_path(target_dir: &Path, target: &str, bin: &str) -> PathBuf {
    target_dir.join(target).join("release").join(bin)
}

/// `.text`'s size in the ELF file at `elf`.
pub fn text_size(elf: &Path) -> Result<u32, String> {
    let bytes = std::fs::read(elf).map_err(|e| format!("{}: {e}", elf.display()))?;
    elf32_text_size(&bytes).ok_or_else(|| format!("no .text in {}", elf.display()))
}

/// The static bound on the stack of a call of `root` in the linked `elf` ([`stack_bound`]):
/// `Ok(None)` when there is no `llvm-objdump` (`rustup component add llvm-tools`; tried when
/// `install_tools`), an error when no bound can be had (recursion, an indirect call, a
/// dynamic SP move) or `root` is not in the binary.
pub fn tick_stack(elf: &Path, root: &str, install_tools: bool) -> Result<Option<u64>, String> {
    let Some(od) = objdump(install_tools) else {
        return Ok(None);
    };
    let dis = Command::new(od)
        .args(["-d", "--no-show-raw-insn"])
        .arg(elf)
        .output()
        .map_err(|e| format!("llvm-objdump: {e}"))?;
    let dis = String::from_utf8_lossy(&dis.stdout);
    let f = frames(&dis);
    if !f.contains_key(root) {
        return Err(format!("no function `{root}` in {}", elf.display()));
    }
    stack_bound(&f, root, &mut Vec::new()).map(Some)
}

/// `.text`'s size in a 32-bit little-endian ELF file (the section header table, read by hand).
pub fn elf32_text_size(elf: &[u8]) -> Option<u32> {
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

/// `llvm-objdump` of the toolchain, if it is there (or, with `install`, can be had by
/// `rustup component add llvm-tools`).
pub fn objdump(install: bool) -> Option<PathBuf> {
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
    if !path.is_file() && install {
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
pub struct Frame {
    pub bytes: u64,
    pub callees: Vec<String>,
    /// Functions this one jumps into part-way (a branch, not a call, to `<f+off>`): LLVM's
    /// tail merging shares a block of `f` (an epilogue, a common tail) with it. Counted like
    /// callees, except that a jump back into a function already on the path is that
    /// function's own code running in a frame the path has already counted, not recursion.
    pub tails: Vec<String>,
    pub unbounded: Vec<String>,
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
pub fn frames(dis: &str) -> std::collections::HashMap<String, Frame> {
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
pub fn stack_bound(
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

#[cfg(test)]
mod tests {
    use super::*;

    const DIS: &str = "
00000100 <tick>:
     100:\tpush\t{r4, r5, r7, lr}
     102:\tsub\tsp, #16
     104:\tbl\t0x200 <leaf>
     108:\tpop\t{r4, r5, r7, pc}

00000200 <leaf>:
     200:\tpush\t{r7, lr}
     202:\tbx\tlr
";

    #[test]
    fn the_stack_bound_is_the_frame_plus_the_deepest_callee() {
        let f = frames(DIS);
        assert_eq!(f.get("tick").map(|f| f.bytes), Some(32));
        assert_eq!(stack_bound(&f, "tick", &mut Vec::new()), Ok(40));
    }

    #[test]
    fn recursion_and_indirect_calls_have_no_bound() {
        let rec = format!("{DIS}     204:\tbl\t0x100 <tick>\n");
        assert!(stack_bound(&frames(&rec), "tick", &mut Vec::new()).is_err());
        let ind = DIS.replace("bl\t0x200 <leaf>", "blx\tr3");
        assert!(stack_bound(&frames(&ind), "tick", &mut Vec::new()).is_err());
    }

    #[test]
    fn text_size_refuses_what_is_not_a_32_bit_elf() {
        assert_eq!(elf32_text_size(b"not an elf"), None);
        assert_eq!(elf32_text_size(b"\x7fELF\x02\x01"), None);
    }
}
