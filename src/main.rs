//! `mindartc`: the command-line front of the MBL compiler and runtime. A thin layer: it parses
//! arguments, calls `mindart-lang` and `mindart-runtime`, prints, and picks the exit code
//! (0 clean, 1 errors in the input program, 2 usage or I/O errors). No language logic here.

mod cmd;

/// mimalloc instead of the system allocator: a team of thousands of robots allocates the same
/// few block sizes per robot, which mimalloc keeps together in huge-page-friendly segments, so
/// a tick walks fewer pages (docs/benchmarks.md, team section).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "mindartc",
    version,
    about = "Compiler and runtime for MinDART robot behavior programs (MBL)",
    long_about = "Compiler and runtime for MinDART robot behavior programs (MBL).\n\n\
        `check` type-checks a program with physical units and proves it free of priority \
        inversion, blocking past deadlines, re-entrancy hazards, device races and deadlock; \
        `run` executes it on a simulated MinDART team; `experiment` runs a plan of conditions \
        for any program, or reproduces the paper's Tables 1 and 2; `build --emit rust` writes a no_std firmware crate.\n\n\
        Exit codes: 0 success (warnings allowed), 1 the program has errors, 2 usage or I/O error."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check programs: syntax, names, types and units, well-formedness and hazards
    Check(cmd::check::CheckArgs),
    /// Format .mbl files in place (or check that they are formatted)
    Fmt(cmd::fmt::FmtArgs),
    /// Print the page of a diagnostic code, with a failing and a fixed example
    Explain(cmd::explain::ExplainArgs),
    /// Print a program's state machine, lock-order graph or device use as Graphviz DOT
    Graph(cmd::graph::GraphArgs),
    /// Run a program on a simulated MinDART team and print what the team did
    Run(cmd::run::RunArgs),
    /// Turn a run's trace into one self-contained HTML page that replays it: the arena, and
    /// per robot its state, running behavior, locks, misses and vars over time
    Replay(cmd::replay::ReplayArgs),
    /// Run an experiment plan (factors or named conditions, any program), or the paper's grid
    /// with Tables 1 and 2 beside the paper's
    Experiment(cmd::experiment::ExperimentArgs),
    /// Merge the output directories of `experiment --shard K/N` runs into one (refusing shards
    /// of another plan, program or scenario)
    Merge(cmd::experiment::MergeArgs),
    /// Emit a no_std Rust firmware crate for a program
    Build(cmd::build::BuildArgs),
    /// Explore every schedule of one robot: exact worst-case blocking, hazards with shortest
    /// replayable counterexamples
    #[command(long_about = cmd::verify::LONG_ABOUT)]
    Verify(cmd::verify::VerifyArgs),
    /// Run the language server on stdin/stdout (for editors; see docs/editors.md)
    Lsp(cmd::lsp::LspArgs),
}

fn main() -> ExitCode {
    cmd::install_closed_pipe_hook();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let code = match cli.command {
        Command::Check(a) => cmd::check::run(a),
        Command::Fmt(a) => cmd::fmt::run(a),
        Command::Lsp(a) => cmd::lsp::run(a),
        Command::Explain(a) => cmd::explain::run(a),
        Command::Graph(a) => cmd::graph::run(a),
        Command::Run(a) => cmd::run::run(a),
        Command::Replay(a) => cmd::replay::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Merge(a) => cmd::experiment::merge(a),
        Command::Build(a) => cmd::build::run(a),
        Command::Verify(a) => cmd::verify::run(a),
    };
    ExitCode::from(code)
}
