//! Rule F-1/F-3 on the real thing: the forager's emitted crate, written by `write_crate` as
//! `mindartc build` writes it, builds on its own as a `no_std` library with zero warnings
//! (`-D warnings`), and its own tests (`size_of::<Program>() == STATE_BYTES`, and the two of
//! its mock board, rule F-8) pass.

use std::process::Command;

#[test]
fn f1_f3_forager_crate_builds_warning_free_and_its_size_test_passes() {
    let dir = firmware_tests::crate_dir("ex_forager");
    assert!(
        dir.join("Cargo.toml").is_file(),
        "build.rs wrote no crate at {}",
        dir.display()
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = dir.join("../../standalone-target");
    let out = Command::new(cargo)
        .args(["test", "--offline", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", &target)
        .env("RUSTFLAGS", "-D warnings")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .output()
        .expect("cargo runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "emitted crate failed to build or test:\n{text}"
    );
    assert!(
        text.contains("3 passed"),
        "the size test and the mock board's two tests (F-8) did not all run:\n{text}"
    );
}
