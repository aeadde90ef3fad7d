//! Sharded evaluation of a study for clusters: a plan is split round-robin into N shards,
//! each evaluated by an independent process into a part file; merging the parts gives the
//! same result as one run (every value and key, except the wall time, which is the sum of
//! the parts').

use super::evaluate::{IndexedValue, NodeFailure, evaluate_subset};
use super::study::{StudyPlan, StudyResult, assemble};
use anyhow::{Result, bail};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// The values of one shard, with the plan they belong to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardPart {
    /// The whole plan (so that merging needs nothing else).
    pub plan: StudyPlan,
    /// A digest of the plan, to refuse merging parts of different plans.
    pub plan_digest: String,
    /// This shard, from 1.
    pub shard: usize,
    /// The number of shards.
    pub shards: usize,
    /// (point index, value or None where it failed).
    pub values: Vec<IndexedValue>,
    /// The failed points.
    pub failures: Vec<NodeFailure>,
    /// Wall time of this shard [s].
    pub wall_time_s: f64,
}

/// FNV-1a (64 bit) of the plan's JSON: a cheap fingerprint, not a cryptographic hash.
pub fn plan_digest(plan: &StudyPlan) -> Result<String> {
    let text = serde_json::to_string(plan)?;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    Ok(format!("{h:016x}"))
}

/// The point indices of shard `shard` (from 1) of `shards`: every shards-th point.
pub fn shard_indices(points: usize, shard: usize, shards: usize) -> Vec<usize> {
    (shard - 1..points).step_by(shards).collect()
}

/// Parses `I/N` with 1 <= I <= N.
pub fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--shard '{s}' is not of the form I/N (e.g. 2/8)"))?;
    let (i, n): (usize, usize) = (
        i.trim()
            .parse()
            .map_err(|_| format!("--shard '{s}': '{i}' is not a whole number"))?,
        n.trim()
            .parse()
            .map_err(|_| format!("--shard '{s}': '{n}' is not a whole number"))?,
    );
    if n == 0 || i == 0 || i > n {
        return Err(format!("--shard '{s}' is invalid: it needs 1 <= I <= N"));
    }
    Ok((i, n))
}

/// Evaluates one shard of a plan.
pub fn eval_shard(
    plan: &StudyPlan,
    shard: usize,
    shards: usize,
    checkpoint: Option<&Path>,
) -> Result<ShardPart> {
    let start = Instant::now();
    let indices = shard_indices(plan.points.len(), shard, shards);
    let label = format!("shard {shard}/{shards}");
    let (values, failures) = evaluate_subset(plan, &indices, &label, checkpoint)?;
    Ok(ShardPart {
        plan: plan.clone(),
        plan_digest: plan_digest(plan)?,
        shard,
        shards,
        values,
        failures,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Merges the parts of all shards into the study result.
pub fn merge(parts: &[ShardPart]) -> Result<StudyResult> {
    let Some(first) = parts.first() else {
        bail!("no part files to merge");
    };
    let n = first.shards;
    let mut seen = vec![false; n];
    for p in parts {
        if p.plan_digest != first.plan_digest || p.plan != first.plan {
            bail!(
                "shard {}/{} belongs to a different plan (digest {} against {})",
                p.shard,
                p.shards,
                p.plan_digest,
                first.plan_digest
            );
        }
        if p.shards != n || p.shard == 0 || p.shard > n {
            bail!(
                "shard {}/{} does not fit a split into {n} shards",
                p.shard,
                p.shards
            );
        }
        if std::mem::replace(&mut seen[p.shard - 1], true) {
            bail!("shard {}/{n} is given twice", p.shard);
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        bail!("shard {}/{n} is missing", missing + 1);
    }
    let plan = &first.plan;
    let mut values = vec![None; plan.points.len()];
    let mut filled = vec![false; plan.points.len()];
    for p in parts {
        for &(i, v) in &p.values {
            if i >= values.len() || filled[i] {
                bail!("point {i} is out of range or evaluated twice");
            }
            values[i] = v;
            filled[i] = true;
        }
    }
    if let Some(i) = filled.iter().position(|f| !f) {
        bail!("point {i} is in no part");
    }
    let mut failures: Vec<NodeFailure> = parts.iter().flat_map(|p| p.failures.clone()).collect();
    failures.sort_by_key(|f| f.index);
    let wall: f64 = parts.iter().map(|p| p.wall_time_s).sum();
    assemble(plan, &values, failures, wall)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_point_once() {
        for n in 1..=5 {
            let mut all: Vec<usize> = (1..=n).flat_map(|i| shard_indices(23, i, n)).collect();
            all.sort();
            assert_eq!(all, (0..23).collect::<Vec<_>>());
        }
        assert_eq!(parse_shard("2/3"), Ok((2, 3)));
        assert!(parse_shard("0/3").is_err());
        assert!(parse_shard("4/3").is_err());
        assert!(parse_shard("x/3").unwrap_err().contains("'x'"));
        assert!(parse_shard("3").is_err());
    }
}
