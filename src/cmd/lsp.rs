//! `mindartc lsp`: the language server of `mindart-lsp` on stdin/stdout.

use super::usage_error;

#[derive(clap::Args)]
pub struct LspArgs {
    /// Accepted for editors that pass it; stdio is the only transport
    #[arg(long)]
    stdio: bool,
}

pub fn run(_a: LspArgs) -> u8 {
    match mindart_lsp::run_stdio() {
        Ok(()) => 0,
        Err(e) => usage_error(format!("language server: {e}")),
    }
}
