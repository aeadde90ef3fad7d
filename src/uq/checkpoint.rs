//! Checkpoints of a study: one small JSON file per finished point, written atomically
//! (temporary file, then rename), and the plan they belong to, so that a run killed at any
//! moment and restarted with the same command recomputes no finished point and loses none.

use super::evaluate::CriticalSpeeds;
use super::study::StudyPlan;
use crate::output::write_atomic;
use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A checkpoint directory bound to one plan.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    dir: PathBuf,
}

#[derive(Debug, Serialize, Deserialize)]
struct NodeFile {
    index: usize,
    z: Vec<f64>,
    value: CriticalSpeeds,
}

impl Checkpoint {
    /// Opens (creating if needed) the directory for `plan`. A directory that holds another
    /// plan is refused, so results of different studies never mix.
    pub fn open(dir: &Path, plan: &StudyPlan) -> Result<Self> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create checkpoint directory '{}'", dir.display()))?;
        let manifest = dir.join("plan.json");
        let text = serde_json::to_string(plan)?;
        if manifest.exists() {
            let old = std::fs::read_to_string(&manifest)
                .with_context(|| format!("cannot read '{}'", manifest.display()))?;
            if old != text {
                bail!(
                    "checkpoint directory '{}' belongs to a different study (its plan.json differs); use another directory",
                    dir.display()
                );
            }
        } else {
            write_atomic(&manifest, text.as_bytes())?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    fn path(&self, index: usize) -> PathBuf {
        self.dir.join(format!("node-{index:07}.json"))
    }

    /// The recorded value of point `index`, if there is one for exactly these coordinates.
    pub fn load(&self, index: usize, z: &[f64]) -> Option<CriticalSpeeds> {
        let text = std::fs::read_to_string(self.path(index)).ok()?;
        let node: NodeFile = serde_json::from_str(&text).ok()?;
        (node.index == index && node.z == z).then_some(node.value)
    }

    /// Records the value of point `index`.
    pub fn store(&self, index: usize, z: &[f64], value: &CriticalSpeeds) -> Result<()> {
        let node = NodeFile {
            index,
            z: z.to_vec(),
            value: *value,
        };
        write_atomic(&self.path(index), serde_json::to_string(&node)?.as_bytes())
    }
}
