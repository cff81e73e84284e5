//! Emits the firmware of every test program into `OUT_DIR`: for each, the crate's modules (for
//! `include` into this crate under `#[deny(warnings)]`), a port adapter for the differential
//! tests, and the whole stand-alone crate under `OUT_DIR/crates/NAME` (built by a test).

#[path = "fixtures.rs"]
#[allow(dead_code)]
mod fixtures;

use mindart_lang::emit::{adapter, emit_rust, write_crate};
use mindart_lang::ir::Module;
use mindart_lang::source::SourceMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn programs() -> Vec<(String, Module, SourceMap)> {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    fixtures::all_programs(&examples)
        .into_iter()
        // Programs that do not check clean (the hazard examples' `_fail` halves, the paper's
        // forager) are not emitted; `tests/programs.rs` pins the list.
        .filter_map(|(name, origin)| fixtures::load(&origin).map(|(m, s)| (name, m, s)))
        .collect()
}

fn write(path: &Path, text: &str) {
    if let Some(d) = path.parent() {
        if let Err(e) = std::fs::create_dir_all(d) {
            panic!("cannot create {}: {e}", d.display());
        }
    }
    if let Err(e) = std::fs::write(path, text) {
        panic!("cannot write {}: {e}", path.display());
    }
}

fn main() {
    println!("cargo:rerun-if-changed=fixtures.rs");
    println!("cargo:rerun-if-changed=exprgen.rs");
    println!("cargo:rerun-if-changed=../examples");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap_or_else(|_| ".".into()));
    let mut index = String::new();
    let mut table = String::from("/// `(name, STATE_BYTES)` of every emitted program.\npub const PROGRAMS: &[(&str, usize)] = &[\n");
    let mut runner = String::from("/// Run the firmware of program `name` on `port` (see each `adapter::run`).\npub fn run_firmware<P: mindart_runtime::port::RobotPort>(\n    name: &str,\n    port: &mut P,\n    until_ms: u32,\n    dt_ms: u32,\n    before: &mut dyn FnMut(&mut P, u32),\n) -> Option<Vec<mindart_runtime::trace::TraceEvent>> {\n    match name {\n");
    for (name, module, sources) in programs() {
        let krate = emit_rust(
            &module,
            &mindart_lang::analysis::analyze(&module),
            &sources,
            &format!("{name}-firmware"),
        );
        let dir = out.join(&name);
        for (file, rel) in [
            ("mathf.rs", "src/mathf.rs"),
            ("sem.rs", "src/sem.rs"),
            ("program.rs", "src/program.rs"),
            ("mock.rs", "src/mock.rs"),
        ] {
            write(&dir.join(file), krate.file(rel).unwrap_or_default());
        }
        write(&dir.join("adapter.rs"), &adapter::port_adapter(&module));
        write(&dir.join("board.rs"), &adapter::probe_board(&module));
        if let Err(e) = write_crate(&krate, &out.join("crates").join(&name), true) {
            panic!("cannot write crate {name}: {e}");
        }
        let d = dir.display();
        let _ = writeln!(
            index,
            "/// Firmware of test program `{name}`.\npub mod {name} {{\n    #[path = \"{d}/mathf.rs\"]\n    #[allow(clippy::all)]\n    pub mod mathf;\n    #[path = \"{d}/sem.rs\"]\n    #[allow(clippy::all)]\n    pub mod sem;\n    #[path = \"{d}/program.rs\"]\n    #[deny(warnings)]\n    #[allow(clippy::all)]\n    pub mod program;\n    #[path = \"{d}/mock.rs\"]\n    #[deny(warnings)]\n    #[allow(clippy::all)]\n    pub mod mock;\n    #[path = \"{d}/adapter.rs\"]\n    #[allow(clippy::all)]\n    pub mod adapter;\n    /// The link test's board over the deterministic stream of `crate::det` (qemu comparison).\n    pub mod det {{\n        pub use super::program as fw;\n        pub use crate::det::{{sink, Opaque}};\n        #[path = \"{d}/board.rs\"]\n        #[allow(clippy::all)]\n        pub mod board;\n    }}\n}}\n"
        );
        let _ = writeln!(table, "    ({name:?}, {}),", krate.state_bytes);
        let _ = writeln!(
            runner,
            "        {name:?} => Some({name}::adapter::run(port, until_ms, dt_ms, 0, before)),"
        );
    }
    table.push_str("];\n");
    runner.push_str("        _ => None,\n    }\n}\n");
    write(&out.join("programs.rs"), &(index + &table + &runner));
}
