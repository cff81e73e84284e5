//! `mindartc run` (being wired).

#[derive(clap::Args)]
pub struct RunArgs {
    /// The program
    file: std::path::PathBuf,
}

pub fn run(a: RunArgs) -> u8 {
    super::usage_error(format!(
        "{}: `run` is not available in this build yet",
        a.file.display()
    ))
}
