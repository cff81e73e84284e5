#[path = "../../firmware-tests/fixtures.rs"]
mod fixtures;
fn main() {
    let k = mindart_lang::emit::emit_rust(
        &fixtures::mini(),
        &mindart_lang::source::SourceMap::new(),
        "mini-firmware",
    );
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or("/tmp/mini".into()));
    mindart_lang::emit::write_crate(&k, &dir, true).unwrap();
    println!("{}", k.state_bytes);
}
