//! Sharded evaluation of a study for clusters: a plan's chains of neighbouring points
//! (`uq::engine::chains`) are split round-robin into N shards,
//! each evaluated by an independent process into a part file; merging the parts gives the
//! same result as one run (every value and key, except the wall time, which is the sum of
//! the parts').

use super::error::{Result, StudyError};
use super::evaluate::{IndexedValue, NodeFailure, evaluate_subset};
use super::plan::StudyPlan;
pub use super::plan::plan_digest;
use super::study::{StudyResult, assemble};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;
pub use uq::engine::{default_chains, parse_shard, shard_chains};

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

/// Evaluates one shard of a plan.
pub fn eval_shard(
    plan: &StudyPlan,
    shard: usize,
    shards: usize,
    checkpoint: Option<&Path>,
) -> Result<ShardPart> {
    let start = Instant::now();
    let indices = shard_chains(&default_chains(&plan.points), shard, shards).concat();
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

/// Merges the parts of all shards into the study result (the checks are the engine's:
/// one plan, every shard once, every point once).
pub fn merge(parts: &[ShardPart]) -> Result<StudyResult> {
    let views: Vec<_> = parts
        .iter()
        .map(|p| (p.shard, p.shards, p.plan_digest.as_str(), &p.values[..]))
        .collect();
    let first = parts.first().ok_or(uq::engine::ShardError::Empty)?;
    let plan = &first.plan;
    if let Some(p) = parts.iter().find(|p| p.plan != *plan) {
        return Err(StudyError::OtherPlan {
            shard: p.shard,
            shards: p.shards,
            first: first.shard,
            first_of: first.shards,
        });
    }
    let values = uq::engine::merge_values(&views, plan.points.len())?;
    let mut failures: Vec<NodeFailure> = parts.iter().flat_map(|p| p.failures.clone()).collect();
    failures.sort_by_key(|f| f.index);
    let wall: f64 = parts.iter().map(|p| p.wall_time_s).sum();
    assemble(plan, &values, failures, wall)
}
