//! Collects `explain/*.md` into a table so `mindartc explain CODE` needs no files at run time.
use std::io::Write;

fn main() {
    println!("cargo:rerun-if-changed=explain");
    let dir = std::path::Path::new("explain");
    let mut codes: Vec<String> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter_map(|e| e.file_name().into_string().ok())
                .filter(|n| n.ends_with(".md"))
                .collect()
        })
        .unwrap_or_default();
    codes.sort();
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap_or_else(|_| ".".into()))
        .join("explain_table.rs");
    let mut f = match std::fs::File::create(&out) {
        Ok(f) => f,
        Err(e) => panic!("cannot write {}: {e}", out.display()),
    };
    let _ = writeln!(f, "pub static PAGES: &[(&str, &str)] = &[");
    for c in codes {
        let code = c.trim_end_matches(".md");
        let _ = writeln!(
            f,
            "    ({code:?}, include_str!(concat!(env!(\"CARGO_MANIFEST_DIR\"), \"/explain/{c}\"))),"
        );
    }
    let _ = writeln!(f, "];");
}
