//! `mindartc explain CODE`.

use mindart_lang::explain;

#[derive(clap::Args)]
pub struct ExplainArgs {
    /// A diagnostic code such as E0302 (case-insensitive)
    code: Option<String>,
    /// List every code that has a page
    #[arg(long)]
    list: bool,
}

pub fn run(a: ExplainArgs) -> u8 {
    match (a.code, a.list) {
        (Some(code), false) => match explain::page(&code) {
            Some(p) => {
                print!("{p}");
                0
            }
            None => super::usage_error(format!(
                "no page for `{code}`; `mindartc explain --list` lists the codes"
            )),
        },
        _ => {
            for c in explain::codes() {
                let title = explain::page(c)
                    .and_then(|p| p.lines().next())
                    .unwrap_or("")
                    .trim_start_matches('#')
                    .trim();
                println!("{title}");
            }
            0
        }
    }
}
