//! Sharded evaluation for clusters: a plan's chains of nodes split round-robin into N shards, each
//! evaluated by an independent process; merging checks that every part belongs to the
//! same plan (digest), every shard is there exactly once and every node is covered once.

use thiserror::Error;

/// The chains of shard `shard` (from 1) of `shards`: every shards-th chain of `chains`
/// (see [`super::chains`]), so that a node sees the same predecessor in a shard as in a
/// run of the whole plan.
pub fn shard_chains(chains: &[Vec<usize>], shard: usize, shards: usize) -> Vec<Vec<usize>> {
    chains
        .iter()
        .skip(shard - 1)
        .step_by(shards)
        .cloned()
        .collect()
}

/// A `--shard I/N` that is not one.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ShardSpecError {
    /// Not of the form I/N.
    #[error("--shard '{0}' is not of the form I/N (e.g. 2/8)")]
    Form(String),
    /// I or N is not a whole number.
    #[error("--shard '{spec}': '{part}' is not a whole number")]
    NotANumber { spec: String, part: String },
    /// Not 1 <= I <= N.
    #[error("--shard '{0}' is invalid: it needs 1 <= I <= N")]
    OutOfRange(String),
}

/// Parses `I/N` with 1 <= I <= N.
pub fn parse_shard(s: &str) -> Result<(usize, usize), ShardSpecError> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| ShardSpecError::Form(s.into()))?;
    let number = |part: &str| {
        part.trim()
            .parse::<usize>()
            .map_err(|_| ShardSpecError::NotANumber {
                spec: s.into(),
                part: part.into(),
            })
    };
    let (i, n) = (number(i)?, number(n)?);
    if n == 0 || i == 0 || i > n {
        return Err(ShardSpecError::OutOfRange(s.into()));
    }
    Ok((i, n))
}

/// Parts that do not make up one plan.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ShardError {
    /// Nothing to merge.
    #[error("no part files to merge")]
    Empty,
    /// A part of another plan.
    #[error(
        "shard {shard}/{shards} belongs to a different plan (digest {digest} against {expected})"
    )]
    OtherPlan {
        shard: usize,
        shards: usize,
        digest: String,
        expected: String,
    },
    /// A part of another split.
    #[error("shard {shard}/{shards} does not fit a split into {expected} shards")]
    OtherSplit {
        shard: usize,
        shards: usize,
        expected: usize,
    },
    /// A shard twice.
    #[error("shard {shard}/{shards} is given twice")]
    Twice { shard: usize, shards: usize },
    /// A shard missing.
    #[error("shard {shard}/{shards} is missing")]
    Missing { shard: usize, shards: usize },
    /// A node out of range or in two parts.
    #[error("point {0} is out of range or evaluated twice")]
    NodeTwice(usize),
    /// A node in no part.
    #[error("point {0} is in no part")]
    NodeMissing(usize),
}

/// One part as the merge sees it: (shard, shards, plan digest, (node, value) pairs).
pub type PartView<'a, V> = (usize, usize, &'a str, &'a [(usize, V)]);

/// Merges the (node, value) pairs of all parts into one value per node, after checking
/// that the parts are the shards 1..=N of one plan with `points` nodes.
pub fn merge_values<V: Clone>(
    parts: &[PartView<'_, V>],
    points: usize,
) -> Result<Vec<V>, ShardError> {
    let Some(&(_, n, expected, _)) = parts.first() else {
        return Err(ShardError::Empty);
    };
    let mut seen = vec![false; n];
    for &(shard, shards, digest, _) in parts {
        if digest != expected {
            return Err(ShardError::OtherPlan {
                shard,
                shards,
                digest: digest.into(),
                expected: expected.into(),
            });
        }
        if shards != n || shard == 0 || shard > n {
            return Err(ShardError::OtherSplit {
                shard,
                shards,
                expected: n,
            });
        }
        if std::mem::replace(&mut seen[shard - 1], true) {
            return Err(ShardError::Twice { shard, shards: n });
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(ShardError::Missing {
            shard: missing + 1,
            shards: n,
        });
    }
    let mut values: Vec<Option<V>> = vec![None; points];
    for &(_, _, _, pairs) in parts {
        for (i, v) in pairs {
            match values.get_mut(*i) {
                Some(slot @ None) => *slot = Some(v.clone()),
                _ => return Err(ShardError::NodeTwice(*i)),
            }
        }
    }
    values
        .into_iter()
        .enumerate()
        .map(|(i, v)| v.ok_or(ShardError::NodeMissing(i)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_point_once_and_merge_back() {
        // the chains of `count` scattered points on a line
        let shard_indices = |count: usize, i: usize, n: usize| {
            let points: Vec<Vec<f64>> = (0..count).map(|k| vec![(k as f64 * 0.7).sin()]).collect();
            shard_chains(&super::super::chains::chains(&points, 4, 10.0), i, n).concat()
        };
        for n in 1..=5 {
            let mut all: Vec<usize> = (1..=n).flat_map(|i| shard_indices(23, i, n)).collect();
            all.sort();
            assert_eq!(all, (0..23).collect::<Vec<_>>());
        }
        assert_eq!(parse_shard("2/3"), Ok((2, 3)));
        assert_eq!(
            parse_shard("0/3"),
            Err(ShardSpecError::OutOfRange("0/3".into()))
        );
        assert_eq!(
            parse_shard("4/3"),
            Err(ShardSpecError::OutOfRange("4/3".into()))
        );
        assert_eq!(
            parse_shard("x/3"),
            Err(ShardSpecError::NotANumber {
                spec: "x/3".into(),
                part: "x".into()
            })
        );
        assert_eq!(parse_shard("3"), Err(ShardSpecError::Form("3".into())));
        let a: Vec<(usize, f64)> = shard_indices(5, 1, 2)
            .into_iter()
            .map(|i| (i, i as f64))
            .collect();
        let b: Vec<(usize, f64)> = shard_indices(5, 2, 2)
            .into_iter()
            .map(|i| (i, i as f64))
            .collect();
        let merged = merge_values(&[(2, 2, "d", &b[..]), (1, 2, "d", &a[..])], 5).unwrap();
        assert_eq!(merged, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            merge_values(&[(1, 2, "d", &a[..])], 5),
            Err(ShardError::Missing {
                shard: 2,
                shards: 2
            })
        );
        assert!(matches!(
            merge_values(&[(1, 2, "d", &a[..]), (2, 2, "e", &b[..])], 5),
            Err(ShardError::OtherPlan { .. })
        ));
        assert_eq!(
            merge_values(&[(1, 2, "d", &a[..]), (1, 2, "d", &a[..])], 5),
            Err(ShardError::Twice {
                shard: 1,
                shards: 2
            })
        );
    }
}
