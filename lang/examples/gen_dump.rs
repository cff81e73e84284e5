//! Print a generated program: `cargo run --example gen_dump -- SEED SIZE`.
fn main() {
    let mut a = std::env::args()
        .skip(1)
        .map(|x| x.parse::<u64>().unwrap_or(1));
    let (seed, size) = (a.next().unwrap_or(1), a.next().unwrap_or(6));
    print!(
        "{}",
        mindart_lang::analysis::gen::generate_program(seed, size as usize)
    );
}
