//! Shards: splitting a plan's jobs over independent processes (a Slurm job array, GNU
//! parallel) so each writes its own `runs.csv`, later merged. Job `i` belongs to shard
//! `(i mod n) + 1`: round robin, so every shard gets a mix of slow and fast conditions.
//!
//! Knows only job indices; nothing of what a job runs.

use std::fmt;
use std::str::FromStr;

/// Shard `k` of `n`, 1-based (`--shard K/N`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    k: u32,
    n: u32,
}

impl Shard {
    /// `k` must be in `1..=n`.
    pub fn new(k: u32, n: u32) -> Result<Shard, ShardError> {
        if n == 0 {
            return Err(ShardError::ZeroShards);
        }
        if k == 0 || k > n {
            return Err(ShardError::OutOfRange { k, n });
        }
        Ok(Shard { k, n })
    }

    pub fn k(self) -> u32 {
        self.k
    }

    pub fn n(self) -> u32 {
        self.n
    }

    /// Whether job `index` is this shard's.
    pub fn contains(self, index: usize) -> bool {
        index % self.n as usize + 1 == self.k as usize
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// A `--shard` value that is not `K/N` with `1 <= K <= N`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardError {
    Syntax(String),
    ZeroShards,
    OutOfRange { k: u32, n: u32 },
}

impl fmt::Display for ShardError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShardError::Syntax(s) => {
                write!(f, "`{s}` is not a shard; write K/N, e.g. 3/8")
            }
            ShardError::ZeroShards => write!(f, "the number of shards must be at least 1"),
            ShardError::OutOfRange { k, n } => {
                write!(f, "shard {k}/{n}: K must be between 1 and {n}")
            }
        }
    }
}

impl std::error::Error for ShardError {}

impl FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let syntax = || ShardError::Syntax(s.to_string());
        let (k, n) = s.trim().split_once('/').ok_or_else(syntax)?;
        let k: u32 = k.trim().parse().map_err(|_| syntax())?;
        let n: u32 = n.trim().parse().map_err(|_| syntax())?;
        Shard::new(k, n)
    }
}
