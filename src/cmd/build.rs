//! `mindartc build FILE --emit rust -o DIR [--name CRATE] [--force] [--measure]`: a
//! `#![no_std]` firmware crate for a program that checks clean, and the sizes of that
//! program: its static RAM always (the emitted state layout) and an estimate of its `.text`,
//! and with `--measure` the
//! `.text` and the tick's stack bound of the crate linked for `thumbv7em-none-eabihf`
//! (`mindart-measure`, the code the no-panic link test runs).

use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS, EXIT_USAGE};
use mindart_lang::emit::adapter::probe_board;
use mindart_lang::emit::{default_crate_name, emit_rust, write_crate};
use mindart_lang::ir::Module;
use mindart_lang::pipeline::compile_path;
use std::path::{Path, PathBuf};

/// The target `--measure` links for (Cortex-M4F, the MinDART board's class).
pub const MEASURE_TARGET: &str = "thumbv7em-none-eabihf";

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Emit {
    /// A no_std Rust library crate with a generated `Hal` trait
    Rust,
}

#[derive(clap::Args)]
pub struct BuildArgs {
    /// The program
    file: PathBuf,
    /// What to emit
    #[arg(long, value_enum, default_value = "rust")]
    emit: Emit,
    /// Output directory (created; replaced only if mindartc wrote it, or with --force)
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    out: PathBuf,
    /// Crate name (default: the program's name in kebab case + `-firmware`)
    #[arg(long)]
    name: Option<String>,
    /// Replace DIR even if it is not a crate mindartc wrote
    #[arg(long)]
    force: bool,
    /// Override a param's value in the firmware's defaults, e.g. `localize_time=18s`
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// How to print diagnostics
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
    /// Also link the crate for thumbv7em-none-eabihf (release) and report its .text and the
    /// tick's static stack bound (needs `rustup target add thumbv7em-none-eabihf`)
    #[arg(long)]
    measure: bool,
}

pub fn run(a: BuildArgs) -> u8 {
    let c = match compile_path(&a.file, &a.set) {
        Ok(c) => c,
        Err(e) => return usage_error(format!("cannot read {}: {e}", a.file.display())),
    };
    emit_diagnostics(&c.diagnostics, &c.sources, a.format);
    let Some((module, analysis)) = c.clean() else {
        eprintln!(
            "error: {}: not built: the program does not check clean",
            a.file.display()
        );
        return EXIT_ERRORS;
    };
    let name = a
        .name
        .clone()
        .unwrap_or_else(|| default_crate_name(&module.name));
    if !valid_crate_name(&name) {
        return usage_error(format!(
            "`{name}` is not a valid crate name (letters, digits, `-` and `_`, starting with a letter)"
        ));
    }
    let Emit::Rust = a.emit;
    let krate = emit_rust(module, analysis, &c.sources, &name);
    if let Err(e) = write_crate(&krate, &a.out, a.force) {
        return usage_error(e);
    }
    println!("wrote crate `{}` to {}", krate.name, a.out.display());
    println!(
        "static RAM: {} bytes (the program's state, `STATE_BYTES`; no heap)",
        krate.state_bytes
    );
    if !a.measure {
        let instructions: usize = module
            .states
            .iter()
            .flat_map(|s| &s.behaviors)
            .map(|b| b.code.len())
            .sum();
        println!(
            "{MEASURE_TARGET}: .text about {} bytes (estimated from its {instructions} instructions; not measured)",
            mindart_measure::text_estimate(instructions)
        );
        println!(
            "tick stack: not measured (`--measure` links it for {MEASURE_TARGET} and reports the measured .text and the tick's stack bound)"
        );
        return 0;
    }
    // Flash and stack are the target's and the optimizer's: measured by linking (rule F-7).
    match measure(module, &krate.name, &a.out) {
        Ok(m) => {
            println!("{MEASURE_TARGET} (release, linked): .text {} bytes", m.text);
            match m.stack {
                Some(s) => println!("{MEASURE_TARGET}: tick stack at most {s} bytes (static bound)"),
                None => println!(
                    "{MEASURE_TARGET}: tick stack not measured: no llvm-objdump (install it with `rustup component add llvm-tools`)"
                ),
            }
            0
        }
        Err(e) => {
            eprintln!("error: cannot measure the firmware: {e}");
            EXIT_USAGE
        }
    }
}

/// What `--measure` found.
struct Sizes {
    text: u32,
    stack: Option<u64>,
}

/// Link the crate at `dir` (package `package`) with a probe board in a temporary harness and
/// measure it.
fn measure(module: &Module, package: &str, dir: &Path) -> Result<Sizes, String> {
    if !mindart_measure::target_installed(MEASURE_TARGET) {
        return Err(format!(
            "the rustup target {MEASURE_TARGET} is not installed; install it with `rustup target add {MEASURE_TARGET}`"
        ));
    }
    let tmp = tempfile::tempdir().map_err(|e| format!("temporary directory: {e}"))?;
    let crate_dir = std::fs::canonicalize(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let board = tmp.path().join("board.rs");
    mindart_measure::write(&board, &probe_board(module))?;
    let program = mindart_measure::Linked {
        ident: package.replace('-', "_"),
        package: package.to_string(),
        crate_dir,
        board,
    };
    let root = tmp.path().join("harness");
    let target_dir = tmp.path().join("target");
    mindart_measure::write_harness(
        &root,
        std::slice::from_ref(&program),
        &[("firmware", vec![&program])],
    )?;
    let link = mindart_measure::link(&root, &target_dir, MEASURE_TARGET)?;
    if link.reached_panic {
        return Err(format!(
            "a panic is reachable in the firmware (rule F-7):\n{}",
            link.output
        ));
    }
    if !link.ok {
        return Err(format!("the link failed:\n{}", link.output));
    }
    let elf = mindart_measure::elf_path(&target_dir, MEASURE_TARGET, "firmware");
    let text = mindart_measure::text_size(&elf)?;
    let stack = mindart_measure::tick_stack(&elf, &program.tick_symbol(), false)?;
    Ok(Sizes { text, stack })
}

fn valid_crate_name(n: &str) -> bool {
    let mut chars = n.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}
