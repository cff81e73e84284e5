//! `mindartc experiment` and `mindartc merge` (being wired).

#[derive(clap::Args)]
pub struct ExperimentArgs {
    /// Plan file (TOML); the paper's grid when absent
    plan: Option<std::path::PathBuf>,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Shard output directories
    dirs: Vec<std::path::PathBuf>,
}

pub fn run(_a: ExperimentArgs) -> u8 {
    super::usage_error("`experiment` is not available in this build yet")
}

pub fn merge(_a: MergeArgs) -> u8 {
    super::usage_error("`merge` is not available in this build yet")
}
