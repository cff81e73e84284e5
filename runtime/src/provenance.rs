//! Content hashes that say which program, scenario or plan text produced an output: the trace
//! header, an experiment's `plan.toml` and the checks `merge` makes between shards. FNV-1a
//! over the bytes, 64 bits, written `fnv1a64:` and 16 hex digits: it identifies a text (two
//! edits of a program differ), it is not meant to resist a forger.

/// The content hash of `bytes`, e.g. `fnv1a64:cbf29ce484222325` for no bytes.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::content_hash;

    #[test]
    fn known_fnv1a64_values() {
        assert_eq!(content_hash(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "fnv1a64:af63dc4c8601ec8c");
        assert_ne!(content_hash(b"ab"), content_hash(b"ba"));
    }
}
