//! Rule F-9: the board example (`examples/firmware/`, its own crate with its own `Cargo.lock`)
//! embeds the forager's crate exactly as `mindartc build` emits it today, and builds for its
//! target (`thumbv7em-none-eabihf`, an STM32F411) with the commands `docs/firmware.md` gives.
//! The build needs the rustup target and the example's crates from crates.io; without them
//! the test says loudly that it skipped.

use mindart_lang::emit::emit_rust;
use std::path::{Path, PathBuf};
use std::process::Command;

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/firmware")
}

#[test]
fn f9_the_board_example_embeds_the_forager_crate_as_emitted_now() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/forager.mbl");
    let (module, sources) =
        firmware_tests::fixtures::load(&firmware_tests::fixtures::Origin::File(path))
            .expect("the forager checks clean");
    let krate = emit_rust(
        &module,
        &mindart_lang::analysis::analyze(&module),
        &sources,
        "forager-firmware",
    );
    let dir = example().join("forager-firmware");
    for (rel, want) in &krate.files {
        let got = std::fs::read_to_string(dir.join(rel)).unwrap_or_default();
        assert!(
            got == *want,
            "examples/firmware/forager-firmware/{rel} is not what mindartc emits now: run\n  \
             mindartc build examples/forager.mbl -o examples/firmware/forager-firmware"
        );
    }
}

#[test]
fn f9_the_board_example_builds_for_its_target() {
    let target = "thumbv7em-none-eabihf";
    if let Err(why) = mindart_measure::ensure_targets(&[target]) {
        eprintln!("\n*** SKIPPED the board example build: {why} ***\n");
        return;
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("board-example");
    let out = Command::new(cargo)
        .args(["build", "--release", "--locked"])
        .current_dir(example())
        // The example's own `.cargo/config.toml` (target, linker script) must apply.
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("CARGO_BUILD_TARGET")
        // Not the example's own `target/`: `build.rs` watches `examples/`.
        .env("CARGO_TARGET_DIR", &target_dir)
        .output()
        .expect("cargo runs");
    let text = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success()
        && [
            "failed to download",
            "Unable to update registry",
            "failed to get",
            "network",
        ]
        .iter()
        .any(|m| text.contains(m))
    {
        eprintln!("\n*** SKIPPED the board example build: its crates cannot be had:\n{text} ***\n");
        return;
    }
    assert!(
        out.status.success(),
        "the board example did not build:\n{text}"
    );
    let elf = target_dir.join(format!("{target}/release/mindart-board"));
    let text_bytes = mindart_measure::text_size(&elf).unwrap_or_else(|e| panic!("{e}"));
    println!("board example on {target}: .text {text_bytes} bytes");
    // The forager and the drivers fit the smallest flash of the family many times over.
    assert!(text_bytes > 4_096 && text_bytes < 64 * 1024, "{text_bytes}");
}
