//! Deterministic shards of a batch of trials (`--shard I/N`), for batch engines that start the
//! same command `N` times with an index: a Kubernetes Indexed Job (`JOB_COMPLETION_INDEX`), a
//! Slurm array (`SLURM_ARRAY_TASK_ID`).
//!
//! Shards are numbered from 0, as both engines number their tasks. Trial `k` of a batch (its
//! 0-based position in the batch's fixed order) belongs to shard `k mod N`: every trial is in
//! exactly one shard, and consecutive trials, which in a study are of the same size and so of
//! about the same cost, are dealt to different shards, so the shards take about equally long.

use std::fmt;
use std::str::FromStr;

/// Most shards of one batch.
pub const MAX_SHARDS: usize = 100_000;

/// Shard `index` of `count` (`0 <= index < count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 0-based index of this shard.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

/// Why a `--shard` value was refused.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum ShardError {
    /// Not of the form `I/N`.
    #[error(
        "--shard {0:?}: expected I/N, two whole numbers with 0 <= I < N, e.g. --shard 0/4 (shards are numbered from 0, as JOB_COMPLETION_INDEX and SLURM_ARRAY_TASK_ID with --array=0-3)"
    )]
    Syntax(String),
    /// `N` is 0 or above [`MAX_SHARDS`].
    #[error("--shard {index}/{count}: the shard count must be in 1..={MAX_SHARDS}")]
    Count {
        /// Given index.
        index: usize,
        /// Given count.
        count: usize,
    },
    /// `I >= N`.
    #[error(
        "--shard {index}/{count}: the index must be below the count (shards are numbered 0..{count}, so the last is --shard {last}/{count})",
        last = count.saturating_sub(1)
    )]
    Index {
        /// Given index.
        index: usize,
        /// Given count.
        count: usize,
    },
}

impl Shard {
    /// The whole batch as one shard: `0/1`.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 || count > MAX_SHARDS {
            return Err(ShardError::Count { index, count });
        }
        if index >= count {
            return Err(ShardError::Index { index, count });
        }
        Ok(Self { index, count })
    }

    /// Whether trial `k` (0-based position in the batch's order) belongs to this shard.
    pub fn contains(self, k: usize) -> bool {
        k % self.count == self.index
    }

    /// The items of this shard, in batch order.
    pub fn select<T: Clone>(self, batch: &[T]) -> Vec<T> {
        batch
            .iter()
            .enumerate()
            .filter(|(k, _)| self.contains(*k))
            .map(|(_, t)| t.clone())
            .collect()
    }

    /// Whether this is the whole batch (`0/1`).
    pub fn is_all(self) -> bool {
        self.count == 1
    }
}

impl Default for Shard {
    fn default() -> Self {
        Self::ALL
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let syntax = || ShardError::Syntax(s.to_string());
        let (i, n) = s.trim().split_once('/').ok_or_else(syntax)?;
        let index: usize = i.trim().parse().map_err(|_| syntax())?;
        let count: usize = n.trim().parse().map_err(|_| syntax())?;
        Self::new(index, count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_batch() {
        let batch: Vec<usize> = (0..23).collect();
        for count in 1..=7 {
            let mut seen = vec![0; batch.len()];
            for index in 0..count {
                let part = Shard::new(index, count).unwrap().select(&batch);
                // Balanced: sizes differ by at most one.
                assert!(part.len() >= batch.len() / count && part.len() <= batch.len() / count + 1);
                for k in part {
                    seen[k] += 1;
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "{count}: {seen:?}");
        }
    }

    #[test]
    fn bad_shards_say_what_is_wrong() {
        assert_eq!("1/3".parse::<Shard>(), Ok(Shard { index: 1, count: 3 }));
        assert_eq!(" 0 / 1 ".parse::<Shard>(), Ok(Shard::ALL));
        assert!(matches!(
            "3/2".parse::<Shard>(),
            Err(ShardError::Index { index: 3, count: 2 })
        ));
        let text = "3/2".parse::<Shard>().unwrap_err().to_string();
        assert!(text.contains("--shard 1/2"), "{text}");
        assert!(matches!(
            "0/0".parse::<Shard>(),
            Err(ShardError::Count { .. })
        ));
        for bad in ["", "1", "a/b", "-1/2", "1/2/3", "1.5/2"] {
            assert!(
                matches!(bad.parse::<Shard>(), Err(ShardError::Syntax(_))),
                "{bad}"
            );
        }
        assert_eq!(Shard { index: 2, count: 5 }.to_string(), "2/5");
    }
}
