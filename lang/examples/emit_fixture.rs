//! Emit one `.mbl` program's firmware crate: `cargo run --example emit_fixture -- FILE DIR`.
fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(file), Some(dir)) = (args.next(), args.next()) else {
        eprintln!("usage: emit_fixture FILE.mbl DIR");
        std::process::exit(2);
    };
    let comp = match mindart_lang::check::check_path(std::path::Path::new(&file)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{file}: {e}");
            std::process::exit(1);
        }
    };
    for d in &comp.diagnostics {
        eprintln!("{}", mindart_lang::diag::render(d, &comp.sources, false));
    }
    let Some(checked) = comp.checked else {
        std::process::exit(1)
    };
    let mut sources = comp.sources;
    let module = match mindart_lang::ir::lower::lower(&checked, &mut sources, &[]) {
        Ok(m) => m,
        Err(ds) => {
            for d in &ds {
                eprintln!("{}", mindart_lang::diag::render(d, &sources, false));
            }
            std::process::exit(1);
        }
    };
    let a = mindart_lang::analysis::analyze(&module);
    for d in &a.diagnostics {
        eprintln!("{}", mindart_lang::diag::render(d, &sources, false));
    }
    let name = mindart_lang::emit::default_crate_name(&module.name);
    let k = mindart_lang::emit::emit_rust(&module, &a, &sources, &name);
    if let Err(e) = mindart_lang::emit::write_crate(&k, std::path::Path::new(&dir), false) {
        eprintln!("{e}");
        std::process::exit(1);
    }
    println!("{name}: {} bytes of state", k.state_bytes);
}
