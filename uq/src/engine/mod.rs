//! The study engine: where the nodes come from ([`design`]), how a plan is identified
//! ([`digest`]), the parallel evaluation of a user's function at the nodes with
//! checkpoints and progress ([`evaluate`], [`checkpoint`]), chains of neighbouring nodes for
//! warm starts ([`chains`]), and splitting the work into
//! shards and merging them back ([`shard`]). The engine never sees the model: it passes
//! node coordinates to a function and gets named outputs back.

pub mod chains;
pub mod checkpoint;
pub mod design;
pub mod digest;
pub mod evaluate;
pub mod shard;

pub use chains::default_chains;
pub use checkpoint::{Checkpoint, CheckpointError};
pub use design::{Design, Method, Nodes, PlanError, nodes};
pub use digest::digest;
pub use evaluate::{Failure, NodeError, NodeResult, Observer, Silent, evaluate, evaluate_chained};
pub use shard::{ShardError, ShardSpecError, merge_values, parse_shard, shard_chains};
