//! `mindartc build FILE --emit rust -o DIR [--name CRATE] [--force]`: a `#![no_std]` firmware
//! crate for a program that checks clean.

use super::{emit_diagnostics, usage_error, Format, EXIT_ERRORS};
use mindart_lang::emit::{default_crate_name, emit_rust, write_crate, FORAGER_MEASURED};
use mindart_lang::pipeline::compile_path;
use std::path::PathBuf;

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
    println!(
        "wrote crate `{}` to {} (program state: {} bytes of static RAM)",
        krate.name,
        a.out.display(),
        krate.state_bytes
    );
    // Flash and stack are the target's and the optimizer's: measured by linking (rule F-7).
    for m in FORAGER_MEASURED {
        println!(
            "for reference, the forager's firmware on {}: .text {} bytes, tick stack at most {} bytes (docs/firmware.md)",
            m.target, m.text_bytes, m.tick_stack_bytes
        );
    }
    0
}

fn valid_crate_name(n: &str) -> bool {
    let mut chars = n.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}
