//! Issue 17, rule F-2 on real cores: the forager's firmware, run under `qemu-system-arm` on an
//! emulated Cortex-M3 (`lm3s6965evb`, built for `thumbv6m-none-eabi`, soft float) and Cortex-M4F
//! (`mps2-an386`, `thumbv7em-none-eabihf`, the FPU on), does exactly what the same firmware
//! does on the host: both drive the link test's probe board over one
//! deterministic stream of answers (`firmware-tests/qemu/det.rs`) and hash everything the
//! program passes to the board (commands, op starts and aborts, every trace event, with its
//! `now`); the hashes and counts must be equal. Under qemu the stack is also painted and the
//! deepest word the ticks touched is reported (a measurement of this run, with this board's
//! hashing included; not a bound).
//!
//! Needs the two targets and `qemu-system-arm` (Debian package
//! `qemu-system-arm`): the test installs what is missing and says loudly that it skipped when
//! it cannot.

use std::path::{Path, PathBuf};
use std::process::Command;

/// `(target, qemu machine, cpu)`: a Cortex-M3 running v6-M code (soft float) and a Cortex-M4F
/// running v7E-M code with the FPU.
const RUNS: [(&str, &str, &str); 2] = [
    ("thumbv6m-none-eabi", "lm3s6965evb", "cortex-m3"),
    ("thumbv7em-none-eabihf", "mps2-an386", "cortex-m4"),
];
const SEED: u32 = 0x5eed_1234;
const TICKS: u32 = 3000;
const DT_MS: u32 = 100;

fn have_qemu() -> bool {
    Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The reason the test cannot run, after trying to install what is missing.
fn prerequisites() -> Result<(), String> {
    let targets = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    for (target, _, _) in RUNS {
        if !targets.lines().any(|l| l == target) {
            let ok = Command::new("rustup")
                .args(["target", "add", target])
                .status()
                .is_ok_and(|s| s.success());
            if !ok {
                return Err(format!("`rustup target add {target}` failed"));
            }
        }
    }
    if !have_qemu() {
        let _ = Command::new("apt-get")
            .args(["install", "-y", "-qq", "qemu-system-arm"])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status();
        if !have_qemu() {
            return Err("no qemu-system-arm (apt-get install qemu-system-arm failed)".into());
        }
    }
    Ok(())
}

/// `(hash, count, states visited as a bit set)` of the host run.
fn host_run() -> (u32, u32, u32) {
    use firmware_tests::det;
    use firmware_tests::ex_forager::det::board::Board;
    use firmware_tests::ex_forager::program as fw;
    det::reset(SEED);
    let mut program = fw::Program::new(fw::Params::default());
    let mut hal = Board;
    let mut states = 0u32;
    for i in 0..TICKS {
        program.tick(&mut hal, i * DT_MS);
        states |= 1 << program.state().index();
    }
    let (hash, count) = det::hash();
    (hash, count, states)
}

const LINKER_SCRIPT: &str = "MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
  RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}
ENTRY(reset);
SECTIONS
{
  .vectors ORIGIN(FLASH) : { LONG(ORIGIN(RAM) + LENGTH(RAM)); KEEP(*(.vectors.reset)); } > FLASH
  .text : { *(.text .text.*); } > FLASH
  .rodata : { *(.rodata .rodata.*); } > FLASH
  .data : { *(.data .data.*); } > RAM
  .bss (NOLOAD) : { *(.bss .bss.*); } > RAM
  _ebss = .;
  /DISCARD/ : { *(.ARM.exidx .ARM.exidx.* .ARM.extab.*); }
}
";

const MAIN: &str = r#"#![no_std]
#![no_main]

use core::arch::asm;
use core::fmt::Write;
use core::sync::atomic::{AtomicUsize, Ordering};

#[path = "det.rs"]
mod det;

mod forager {
    pub use crate::det::{sink, Opaque};
    pub use ex_forager_firmware as fw;
    #[path = "__BOARD__"]
    pub mod board;
}
use forager::fw;

const PAINT: u32 = 0xA5A5_A5A5;
static TICK_SP: AtomicUsize = AtomicUsize::new(usize::MAX);

extern "C" {
    static _ebss: u32;
}

fn sp() -> usize {
    let sp: usize;
    // SAFETY: reads the stack pointer.
    unsafe { asm!("mov {}, sp", out(reg) sp, options(nomem, nostack)) };
    sp
}

fn semihost(op: u32, arg: usize) {
    // SAFETY: the semihosting call of qemu (`-semihosting`).
    unsafe { asm!("bkpt 0xab", inout("r0") op => _, in("r1") arg, options(nostack)) };
}

struct Line {
    buf: [u8; 160],
    len: usize,
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for b in s.bytes() {
            if self.len + 1 < self.buf.len() {
                self.buf[self.len] = b;
                self.len += 1;
            }
        }
        Ok(())
    }
}

fn print(args: core::fmt::Arguments) {
    let mut l = Line { buf: [0; 160], len: 0 };
    let _ = l.write_fmt(args);
    semihost(0x04, l.buf.as_ptr() as usize); // SYS_WRITE0, NUL-terminated
}

fn exit(ok: bool) -> ! {
    semihost(0x18, if ok { 0x20026 } else { 0x20024 }); // SYS_EXIT
    loop {}
}

/// One tick as its own frame; records the stack pointer it starts from.
#[inline(never)]
fn tick_once(program: &mut fw::Program, hal: &mut forager::board::Board, now: u32) {
    // v6-M has no atomic read-modify-write: a load and a store (one thread).
    let here = sp();
    if here < TICK_SP.load(Ordering::Relaxed) {
        TICK_SP.store(here, Ordering::Relaxed);
    }
    program.tick(hal, now);
}

#[inline(never)]
fn run() {
    det::reset(__SEED__);
    let mut program = fw::Program::new(fw::Params::default());
    let mut hal = forager::board::Board;
    for i in 0..__TICKS__u32 {
        tick_once(&mut program, &mut hal, i * __DT__);
    }
}

#[no_mangle]
pub extern "C" fn reset() -> ! {
    #[cfg(target_abi = "eabihf")]
    // SAFETY: turn on the FPU (CPACR: full access to CP10 and CP11) before any float code.
    unsafe {
        let cpacr = 0xE000_ED88 as *mut u32;
        core::ptr::write_volatile(cpacr, core::ptr::read_volatile(cpacr) | (0xF << 20));
        asm!("dsb", "isb", options(nostack));
    }
    // The linker script's end of .bss; the stack grows down towards it.
    let bottom = core::ptr::addr_of!(_ebss) as usize;
    let top = sp() - 256;
    let mut a = (bottom + 3) & !3;
    while a < top {
        // SAFETY: RAM between .bss and the live stack, used by nothing yet.
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
    run();
    let mut lowest = (bottom + 3) & !3;
    // SAFETY: the same painted RAM, read back.
    while lowest < top && unsafe { core::ptr::read_volatile(lowest as *const u32) } == PAINT {
        lowest += 4;
    }
    let (hash, count) = det::hash();
    let tick_sp = TICK_SP.load(Ordering::Relaxed);
    print(format_args!(
        "MINDARTC hash={hash:08x} count={count} tick_stack={}\n\0",
        tick_sp.saturating_sub(lowest)
    ));
    exit(true)
}

#[link_section = ".vectors.reset"]
#[used]
static RESET: extern "C" fn() -> ! = reset;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    print(format_args!("MINDARTC panic\n\0"));
    exit(false)
}
"#;

fn write(path: &Path, text: &str) {
    mindart_measure::write(path, text).unwrap_or_else(|e| panic!("{e}"));
}

fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(key)?.strip_prefix('='))
}

#[test]
fn f2_forager_under_qemu_on_cortex_m3_and_m4f_hashes_like_the_host() {
    if let Err(why) = prerequisites() {
        eprintln!("\n*** SKIPPED the qemu equivalence test: {why} ***\n");
        return;
    }
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("qemu");
    let root = tmp.join("harness");
    let det = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("qemu/det.rs"))
        .unwrap_or_else(|e| panic!("det.rs: {e}"));
    let board = firmware_tests::probe_board_file("ex_forager");
    write(
        &root.join("Cargo.toml"),
        &format!(
            "[package]\nname = \"qemu-forager\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n[[bin]]\nname = \"qemu-forager\"\npath = \"src/main.rs\"\ntest = false\nbench = false\n\n[dependencies]\nex_forager_firmware = {{ package = \"ex_forager-firmware\", path = {:?} }}\n\n[profile.release]\npanic = \"abort\"\n\n[workspace]\n",
            firmware_tests::crate_dir("ex_forager").display().to_string()
        ),
    );
    write(&root.join("src/det.rs"), &det);
    write(
        &root.join("src/main.rs"),
        &MAIN
            .replace("__BOARD__", &board.display().to_string())
            .replace("__SEED__", &format!("{SEED:#x}"))
            .replace("__TICKS__", &TICKS.to_string())
            .replace("__DT__", &DT_MS.to_string()),
    );
    let script = root.join("qemu.ld");
    write(&script, LINKER_SCRIPT);
    let (hash, count, states) = host_run();
    assert!(count > 1000, "the scenario did little: {count} calls");
    assert_eq!(states, 0b111, "the scenario visits all three states");
    for (target, machine, cpu) in RUNS {
        let line = run_qemu(&tmp, &root, &script, target, machine, cpu);
        assert_eq!(
            field(&line, "hash"),
            Some(format!("{hash:08x}").as_str()),
            "{target}: {line}"
        );
        assert_eq!(
            field(&line, "count"),
            Some(count.to_string().as_str()),
            "{target}: {line}"
        );
        let stack: u32 = field(&line, "tick_stack")
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| panic!("{line}"));
        // This board hashes with `core::fmt`, so its calls are deeper than the probe board's of
        // the static bound; the figure is what this run touched, the formatting included.
        assert!(
            stack > 64 && stack < 8192,
            "{target}: painted tick stack {stack} B"
        );
        eprintln!("qemu {machine} ({cpu}, {target}): {count} board calls hashed {hash:08x} as on the host; painted tick stack {stack} B");
    }
}

/// Build the image for `target` and run it on `machine`; the result line it printed.
fn run_qemu(
    tmp: &Path,
    root: &Path,
    script: &Path,
    target: &str,
    machine: &str,
    cpu: &str,
) -> String {
    let rustflags = format!("-C link-arg=-T{}", script.display());
    let out = mindart_measure::link_with(root, &tmp.join("target"), target, &rustflags)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(out.ok, "building the qemu image failed:\n{}", out.output);
    let elf = tmp.join("target").join(target).join("release/qemu-forager");
    let mut child = Command::new("qemu-system-arm")
        .args(["-machine", machine, "-cpu", cpu, "-nographic"])
        .args(["-monitor", "none", "-serial", "none"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .arg("-kernel")
        .arg(&elf)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run qemu: {e}"));
    // Bounded: the run takes seconds; a hung image is killed after two minutes.
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    while child.try_wait().ok().flatten().is_none() {
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let out = child
        .wait_with_output()
        .unwrap_or_else(|e| panic!("qemu: {e}"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    text.lines()
        .find(|l| l.starts_with("MINDARTC hash="))
        .map(str::to_string)
        .unwrap_or_else(|| {
            panic!(
                "no result from qemu for {target} (status {:?}):\n{text}",
                out.status
            )
        })
}
