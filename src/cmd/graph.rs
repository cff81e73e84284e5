//! `mindartc graph FILE --what fsm|locks|resources [--svg OUT]`: Graphviz DOT on stdout, or
//! SVG through Graphviz's `dot` when it is installed.

use super::{emit_diagnostics, usage_error, write_atomic, Format, EXIT_ERRORS};
use mindart_lang::analysis::{dot, GraphKind};
use mindart_lang::pipeline::compile_path;
use std::path::PathBuf;

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum What {
    /// States and their gotos (labelled by the behavior that jumps)
    Fsm,
    /// Lock-order graph: an edge R -> S when S is locked while R is held
    Locks,
    /// Which behavior uses and locks which device
    Resources,
}

#[derive(clap::Args)]
pub struct GraphArgs {
    /// The program
    file: PathBuf,
    /// Which graph
    #[arg(long, value_enum, default_value = "fsm")]
    what: What,
    /// Render to an SVG file with Graphviz `dot` instead of printing DOT
    #[arg(long, value_name = "OUT.svg")]
    svg: Option<PathBuf>,
    /// Override a param, e.g. `localize_time=18s`
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
}

pub fn run(a: GraphArgs) -> u8 {
    let c = match compile_path(&a.file, &a.set) {
        Ok(c) => c,
        Err(e) => return usage_error(format!("cannot read {}: {e}", a.file.display())),
    };
    let Some(module) = c.module.as_ref() else {
        emit_diagnostics(&c.diagnostics, &c.sources, Format::Human);
        eprintln!("error: {}: no program to draw", a.file.display());
        return EXIT_ERRORS;
    };
    let kind = match a.what {
        What::Fsm => GraphKind::Fsm,
        What::Locks => GraphKind::Locks,
        What::Resources => GraphKind::Resources,
    };
    let text = dot(module, kind);
    let Some(out) = a.svg else {
        print!("{text}");
        return 0;
    };
    let child = std::process::Command::new("dot")
        .arg("-Tsvg")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn();
    let mut child = match child {
        Ok(c) => c,
        Err(_) => {
            return usage_error(
                "--svg needs Graphviz's `dot`, which is not installed \
                 (Debian: apt-get install graphviz); without --svg the DOT text is printed",
            )
        }
    };
    if let Some(mut stdin) = child.stdin.take() {
        use std::io::Write;
        let _ = stdin.write_all(text.as_bytes());
    }
    match child.wait_with_output() {
        Ok(o) if o.status.success() => match write_atomic(&out, &o.stdout) {
            Ok(()) => 0,
            Err(e) => usage_error(format!("cannot write {}: {e}", out.display())),
        },
        Ok(o) => usage_error(format!(
            "dot failed: {}",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Err(e) => usage_error(format!("dot failed: {e}")),
    }
}
