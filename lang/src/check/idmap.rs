//! Tables keyed by the compiler's own numbers: expression ids, spans, `(state, behavior)`
//! indices. Owns the hasher of the checker's side tables and the table of expression types.
//!
//! The checker inserts one entry per expression and per name use, so on a large behavior
//! (issue 18: 100,000 locals) std's SipHash, and above all the cache misses of inserting at
//! random places in tables of hundreds of thousands of entries, were most of its time. These
//! keys are not chosen by the user the way names are: ids are handed out in order by the
//! parser, spans are byte offsets that grow through the file. So the hash keeps the key's last
//! integer as its low 32 bits (the table's bucket: consecutive keys land in consecutive
//! buckets, and inserting in source order walks memory in order) and mixes every integer into
//! the high bits (hashbrown's tag, so keys that share a bucket group are told apart at once).
//! Keys that collide in the low bits lie a table's length apart in the file, so a file of n
//! bytes has at most about sqrt(n) of them per bucket. Maps keyed by names keep std's
//! randomized hasher.

use crate::syntax::ast::ExprId;
use crate::types::Type;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Expression ids from here up are the standard library's; below, the parser numbers the
/// nodes of the user's files densely from 0.
const DENSE_IDS: u32 = super::driver::STDLIB_IDS;

/// The type of every checked expression, by id: a vector indexed by the id for the user's
/// files (their ids are dense, and at most one per byte of source), a map for the standard
/// library's. Filled in source order, so a behavior with 100,000 locals writes memory in
/// order instead of probing a table at random.
#[derive(Clone, Debug, Default)]
pub struct ExprTypes {
    dense: Vec<Option<Type>>,
    sparse: IdMap<ExprId, Type>,
}

impl ExprTypes {
    pub fn insert(&mut self, id: ExprId, ty: Type) {
        if id.0 < DENSE_IDS {
            let i = id.0 as usize;
            if i == self.dense.len() {
                self.dense.push(Some(ty));
                return;
            }
            if i > self.dense.len() {
                self.dense.resize(i + 1, None);
            }
            self.dense[i] = Some(ty);
        } else {
            self.sparse.insert(id, ty);
        }
    }

    pub fn get(&self, id: &ExprId) -> Option<&Type> {
        if id.0 < DENSE_IDS {
            self.dense.get(id.0 as usize).and_then(Option::as_ref)
        } else {
            self.sparse.get(id)
        }
    }

    /// Every `(id, type)`, the user's files first, in id order.
    pub fn iter(&self) -> impl Iterator<Item = (ExprId, &Type)> {
        let dense = self
            .dense
            .iter()
            .enumerate()
            .filter_map(|(i, t)| Some((ExprId(i as u32), t.as_ref()?)));
        dense.chain(self.sparse.iter().map(|(id, t)| (*id, t)))
    }
}

/// A `HashMap` keyed by ids, spans or indices (see the module docs).
pub type IdMap<K, V> = HashMap<K, V, BuildHasherDefault<IdHasher>>;

/// Keeps the last integer written in the low bits and a mix of all of them (murmur3's
/// finalizer over a multiply-rotate fold) in the high bits; see the module docs.
#[derive(Clone, Copy, Default)]
pub struct IdHasher {
    fold: u64,
    last: u64,
}

const K: u64 = 0x9e37_79b9_7f4a_7c15;

impl IdHasher {
    fn add(&mut self, x: u64) {
        self.fold = (self.fold.rotate_left(26) ^ x).wrapping_mul(K);
        self.last = x;
    }
}

impl Hasher for IdHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(w));
        }
    }
    fn write_u8(&mut self, n: u8) {
        self.add(u64::from(n));
    }
    fn write_u16(&mut self, n: u16) {
        self.add(u64::from(n));
    }
    fn write_u32(&mut self, n: u32) {
        self.add(u64::from(n));
    }
    fn write_u64(&mut self, n: u64) {
        self.add(n);
    }
    fn write_usize(&mut self, n: usize) {
        self.add(n as u64);
    }
    fn finish(&self) -> u64 {
        let mut h = self.fold;
        h ^= h >> 33;
        h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
        h ^= h >> 33;
        h = h.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
        h ^= h >> 33;
        (h & !0xffff_ffff) | (self.last & 0xffff_ffff)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::{FileId, Span};
    use std::hash::{BuildHasher, BuildHasherDefault};

    #[test]
    fn consecutive_keys_take_consecutive_buckets_with_distinct_tags() {
        let b = BuildHasherDefault::<IdHasher>::default();
        let span = |start: u32| Span {
            file: FileId(0),
            start,
            end: start + 5,
        };
        let (h1, h2) = (b.hash_one(span(100)), b.hash_one(span(101)));
        assert_eq!((h1 & 0xffff_ffff) + 1, h2 & 0xffff_ffff);
        assert_ne!(h1 >> 57, h2 >> 57);
        // The same offsets in another file share the low bits but not the tag (usually).
        let other = Span {
            file: FileId(1),
            ..span(100)
        };
        assert_ne!(b.hash_one(other), h1);
        let mut m: IdMap<Span, u32> = IdMap::default();
        for i in 0..10_000 {
            m.insert(span(i * 7), i);
        }
        assert_eq!(m.get(&span(700)), Some(&100));
        assert_eq!(m.len(), 10_000);
    }

    #[test]
    fn expression_types_of_user_and_stdlib_ids() {
        let mut t = ExprTypes::default();
        t.insert(ExprId(3), Type::Int);
        t.insert(ExprId(DENSE_IDS + 7), Type::Bool);
        t.insert(ExprId(3), Type::Real);
        assert_eq!(t.get(&ExprId(3)), Some(&Type::Real));
        assert_eq!(t.get(&ExprId(2)), None);
        assert_eq!(t.get(&ExprId(99)), None);
        assert_eq!(t.get(&ExprId(DENSE_IDS + 7)), Some(&Type::Bool));
        let all: Vec<_> = t.iter().collect();
        assert_eq!(
            all,
            vec![
                (ExprId(3), &Type::Real),
                (ExprId(DENSE_IDS + 7), &Type::Bool)
            ]
        );
    }
}
