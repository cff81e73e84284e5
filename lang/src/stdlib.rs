//! The MBL standard library embedded in the compiler: `import "mindart"` resolves here, so a
//! user needs no files beside their program.

/// `(import name, file name shown in diagnostics, source)`.
pub static STDLIB: &[(&str, &str, &str)] = &[(
    "mindart",
    "<stdlib>/mindart.mbl",
    include_str!("../../stdlib/mindart.mbl"),
)];

pub fn lookup(name: &str) -> Option<(&'static str, &'static str)> {
    STDLIB
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, file, src)| (*file, *src))
}
