//! `mindartc build` (being wired).

#[derive(clap::Args)]
pub struct BuildArgs {
    /// The program
    file: std::path::PathBuf,
}

pub fn run(a: BuildArgs) -> u8 {
    super::usage_error(format!(
        "{}: `build` is not available in this build yet",
        a.file.display()
    ))
}
