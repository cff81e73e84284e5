//! The emitted crate of a small hand-built program (rule F-1: readable, formatted, one `match`
//! arm per instruction, comments naming the `.mbl` line), by snapshot; and `write_crate`'s
//! refusal to clobber a directory that is not ours (rule F-5).

#[path = "../../firmware-tests/fixtures.rs"]
#[allow(dead_code)]
mod fixtures;

use mindart_lang::emit::{emit_rust, write_crate, EmitError, MARKER};
use mindart_lang::source::SourceMap;

#[test]
fn f1_emitted_program_of_mini_snapshot() {
    let k = {
        let m = fixtures::mini();
        emit_rust(
            &m,
            &mindart_lang::analysis::analyze(&m),
            &SourceMap::new(),
            "mini-firmware",
        )
    };
    let files: Vec<&str> = k.files.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        files,
        [
            MARKER,
            "Cargo.toml",
            "src/lib.rs",
            "src/mathf.rs",
            "src/sem.rs",
            "src/program.rs",
            "src/mock.rs",
        ]
    );
    assert_eq!(k.file("src/mathf.rs"), Some(mindart_lang::emit::MATHF));
    assert_eq!(k.file("src/sem.rs"), Some(mindart_lang::emit::SEM));
    let lib = k.file("src/lib.rs").unwrap_or_default();
    assert!(lib.contains("#![no_std]") && lib.contains("#![forbid(unsafe_code)]"));
    assert!(!k
        .file("Cargo.toml")
        .unwrap_or_default()
        .contains("[dependencies]\n\""));
    insta::assert_snapshot!(k.file("src/program.rs").unwrap_or_default());
}

/// Rule F-1: comments name the `.mbl` line each instruction comes from.
#[test]
fn f1_comments_name_the_source_lines() {
    let comp = mindart_lang::check::check_path(std::path::Path::new("../examples/forager.mbl"))
        .expect("forager readable");
    let checked = comp.checked.expect("forager checks clean");
    let mut sources = comp.sources;
    let module =
        mindart_lang::ir::lower::lower(&checked, &mut sources, &[]).expect("forager lowers");
    let k = emit_rust(
        &module,
        &mindart_lang::analysis::analyze(&module),
        &sources,
        "forager-firmware",
    );
    let program = k.file("src/program.rs").unwrap_or_default();
    assert!(
        program.contains("// forager.mbl:"),
        "no source-line comments"
    );
    assert!(program.contains("fn localize_start(&mut self, now_ms: u32, bound_ms: u32);"));
    assert!(program.contains(
        "fn localize_poll(&mut self, now_ms: u32) -> Poll<Result<Option<Pose>, Self::Error>>;"
    ));
    assert!(program.contains("fn drive(&mut self, left: f32, right: f32);"));
    assert!(program.contains("fn save_turret(&mut self) -> f32;"));
    assert!(
        k.state_bytes <= 1024,
        "forager state {} bytes",
        k.state_bytes
    );
}

#[test]
fn f5_write_crate_refuses_a_foreign_directory_unless_forced() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let k = {
        let m = fixtures::mini();
        emit_rust(
            &m,
            &mindart_lang::analysis::analyze(&m),
            &SourceMap::new(),
            "mini-firmware",
        )
    };
    let dir = tmp.path().join("out");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(dir.join("precious.txt"), "keep me").expect("write");
    match write_crate(&k, &dir, false) {
        Err(EmitError::NotOurs(p)) => assert_eq!(p, dir),
        other => panic!("expected NotOurs, got {other:?}"),
    }
    assert!(
        dir.join("precious.txt").exists(),
        "refusal must not touch the directory"
    );
    write_crate(&k, &dir, true).expect("forced write");
    // Forced, the crate's files are written beside the user's, which are kept (issue 18).
    assert!(dir.join("precious.txt").exists() && dir.join("src/program.rs").exists());
    // Our own output is replaced without --force, and nothing is left beside it.
    write_crate(&k, &dir, false).expect("rewrite of our own crate");
    let siblings: Vec<_> = std::fs::read_dir(tmp.path())
        .expect("ls")
        .filter_map(|e| e.ok())
        .collect();
    assert_eq!(siblings.len(), 1, "temporary directories left behind");
    // A file in the way is an error, not a panic.
    let file = tmp.path().join("file");
    std::fs::write(&file, "x").expect("write");
    assert!(matches!(
        write_crate(&k, &file, true),
        Err(EmitError::NotADirectory(_))
    ));
}
