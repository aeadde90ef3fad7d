//! Checkpoints of a study: one small JSON file per finished node, written atomically
//! (temporary file, then rename), in a directory bound to one plan by its digest, so that a
//! run killed at any moment and restarted recomputes no finished node and loses none.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then a rename,
/// so that a reader never sees a half-written file and a failed write leaves none.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("output path '{}' has no file name", path.display()),
        )
    })?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// A checkpoint directory that cannot be used.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// The directory holds another plan's nodes.
    #[error(
        "checkpoint directory '{dir}' belongs to a different study (its plan digest is {found}, this study's {expected}); use another directory"
    )]
    OtherPlan {
        /// The directory.
        dir: PathBuf,
        /// The digest recorded there.
        found: String,
        /// This plan's digest.
        expected: String,
    },
    /// Reading or writing failed.
    #[error("checkpoint '{path}': {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// A checkpoint directory bound to one plan.
#[derive(Debug, Clone)]
pub struct Checkpoint {
    dir: PathBuf,
}

#[derive(Debug, Serialize, Deserialize)]
struct NodeFile<V> {
    index: usize,
    z: Vec<f64>,
    values: V,
    /// What a chained evaluation hands to the next node (see `evaluate_chained`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    state: Option<serde_json::Value>,
}

impl Checkpoint {
    /// Opens (creating if needed) the directory for the plan with `digest`; `manifest`
    /// (the plan's JSON, for people) is written beside it. A directory bound to another
    /// digest is refused.
    pub fn open(dir: &Path, digest: &str, manifest: &str) -> Result<Self, CheckpointError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| CheckpointError::Io { path, source }
        };
        fs::create_dir_all(dir).map_err(io(dir))?;
        let key = dir.join("plan.digest");
        if key.exists() {
            let found = fs::read_to_string(&key).map_err(io(&key))?;
            if found.trim() != digest {
                return Err(CheckpointError::OtherPlan {
                    dir: dir.to_path_buf(),
                    found: found.trim().to_string(),
                    expected: digest.to_string(),
                });
            }
        } else {
            let plan = dir.join("plan.json");
            write_atomic(&plan, manifest.as_bytes()).map_err(io(&plan))?;
            write_atomic(&key, digest.as_bytes()).map_err(io(&key))?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
        })
    }

    fn path(&self, index: usize) -> PathBuf {
        self.dir.join(format!("node-{index:07}.json"))
    }

    /// The recorded values of node `index`, if there are some for exactly these
    /// coordinates (and of the type asked for).
    pub fn load<V: DeserializeOwned>(&self, index: usize, z: &[f64]) -> Option<V> {
        self.load_with_state(index, z).map(|(v, _)| v)
    }

    /// The values and the state stored for node `index` at coordinates `z`.
    pub fn load_with_state<V: DeserializeOwned>(
        &self,
        index: usize,
        z: &[f64],
    ) -> Option<(V, Option<serde_json::Value>)> {
        let text = fs::read_to_string(self.path(index)).ok()?;
        let node: NodeFile<V> = serde_json::from_str(&text).ok()?;
        (node.index == index && node.z == z).then_some((node.values, node.state))
    }

    /// Records the values of node `index`.
    pub fn store<V: Serialize>(
        &self,
        index: usize,
        z: &[f64],
        values: &V,
    ) -> Result<(), CheckpointError> {
        self.store_with_state(index, z, values, None)
    }

    /// Records node `index` with the state a chained evaluation passes on.
    pub fn store_with_state<V: Serialize>(
        &self,
        index: usize,
        z: &[f64],
        values: &V,
        state: Option<serde_json::Value>,
    ) -> Result<(), CheckpointError> {
        let node = NodeFile {
            index,
            z: z.to_vec(),
            values,
            state,
        };
        let path = self.path(index);
        let text = serde_json::to_string(&node).expect("node files serialize");
        write_atomic(&path, text.as_bytes()).map_err(|source| CheckpointError::Io { path, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_keeps_values_and_refuses_other_plans() {
        let dir = std::env::temp_dir().join(format!("uq-ckpt-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        let c = Checkpoint::open(&dir, "00aa", "{}").unwrap();
        assert_eq!(c.load::<Vec<f64>>(3, &[0.5]), None);
        c.store(3, &[0.5], &vec![1.0, 2.5]).unwrap();
        assert_eq!(c.load(3, &[0.5]), Some(vec![1.0, 2.5]));
        assert_eq!(c.load::<Vec<f64>>(3, &[0.6]), None, "other coordinates");
        assert!(Checkpoint::open(&dir, "00aa", "{}").is_ok());
        let e = Checkpoint::open(&dir, "00bb", "{}")
            .unwrap_err()
            .to_string();
        assert!(e.contains("different study") && e.contains("00aa"), "{e}");
        let _ = fs::remove_dir_all(&dir);
    }
}
