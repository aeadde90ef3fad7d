//! The parallel evaluation of a user's function at a plan's nodes: nodes already in the
//! checkpoint are read, not recomputed; each newly finished node is recorded there at
//! once; an observer sees the progress; a failed node is kept with its kind and reason.

use super::checkpoint::{Checkpoint, CheckpointError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Display;

/// An error of the user's function: its message, and a short kind a study records.
pub trait NodeError: Display {
    /// A short name of the kind of failure (default "error").
    fn kind(&self) -> String {
        "error".into()
    }
}

/// Why a node failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// [`NodeError::kind`].
    pub kind: String,
    /// The message.
    pub reason: String,
}

/// The outcome at one node: its index and its outputs (a vector of numbers, or the
/// caller's own record in [`evaluate_chained`]), or why it failed.
pub type NodeResult<V = Vec<f64>> = (usize, Result<V, Failure>);

/// Progress of an evaluation. Called from the worker threads.
pub trait Observer: Sync {
    /// The evaluation starts: `total` nodes, of which `reused` come from the checkpoint.
    fn started(&self, _total: usize, _reused: usize) {}
    /// A node finished (computed or read).
    fn node_done(&self, _index: usize) {}
    /// Every node is done.
    fn finished(&self) {}
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;
impl Observer for Silent {}

/// A node's outcome as recorded: the values if there are `outputs` of them, else a
/// failure of kind "outputs", or the function's own failure with its kind.
fn node_result<E: NodeError>(r: Result<Vec<f64>, E>, outputs: usize) -> Result<Vec<f64>, Failure> {
    match r {
        Ok(v) if v.len() == outputs => Ok(v),
        Ok(v) => Err(Failure {
            kind: "outputs".into(),
            reason: format!("{} outputs, expected {outputs}", v.len()),
        }),
        Err(e) => Err(Failure {
            kind: e.kind(),
            reason: e.to_string(),
        }),
    }
}

/// Evaluates `f` at `points[i]` for every i in `indices`, in parallel (rayon), reusing
/// and filling `checkpoint`. `outputs` is the number of values `f` returns; a result of
/// another length is a failure of kind "outputs". The results come back in the order
/// of `indices`.
pub fn evaluate<F, E>(
    points: &[Vec<f64>],
    indices: &[usize],
    outputs: usize,
    f: F,
    checkpoint: Option<&Checkpoint>,
    observer: &dyn Observer,
) -> Result<Vec<NodeResult>, CheckpointError>
where
    F: Fn(&[f64]) -> Result<Vec<f64>, E> + Sync,
    E: NodeError,
{
    let reused: Vec<Option<Vec<f64>>> = indices
        .iter()
        .map(|&i| checkpoint.and_then(|c| c.load::<Vec<f64>>(i, &points[i])))
        .collect();
    observer.started(indices.len(), reused.iter().flatten().count());
    let results: Vec<Result<NodeResult, CheckpointError>> = indices
        .par_iter()
        .zip(reused)
        .map(|(&i, old)| {
            if let Some(v) = old {
                observer.node_done(i);
                return Ok((i, Ok(v)));
            }
            let z = &points[i];
            let r = node_result(f(z), outputs);
            if let (Ok(v), Some(c)) = (&r, checkpoint) {
                c.store(i, z, v)?;
            }
            observer.node_done(i);
            Ok((i, r))
        })
        .collect();
    observer.finished();
    results.into_iter().collect()
}

/// A node read from a checkpoint: its values and the state stored with it.
type Stored<V> = (V, Option<serde_json::Value>);

/// Evaluates `f` along `chains` (lists of indices into `points`, e.g. from
/// [`super::chains::default_chains`]): the chains in parallel, each in order, where `f`
/// gets a node's coordinates and the state its predecessor in the chain left (None at a
/// chain's first node, or `initial` when given: e.g. the state at the centre of the
/// nodes, computed once) and returns the outputs and the state for the next node. A node
/// read from the checkpoint hands on the state stored with it, so a resumed run computes
/// every node from the same predecessor state as a run in one go. Results come back in
/// the order of the chains' concatenation. The outputs are the caller's record `V`
/// (stored in the checkpoint as its JSON).
pub fn evaluate_chained<F, E, S, V>(
    points: &[Vec<f64>],
    chains: &[Vec<usize>],
    f: F,
    initial: Option<&S>,
    checkpoint: Option<&Checkpoint>,
    observer: &dyn Observer,
) -> Result<Vec<NodeResult<V>>, CheckpointError>
where
    F: Fn(&[f64], Option<&S>) -> (Result<V, E>, Option<S>) + Sync,
    E: NodeError,
    S: Serialize + serde::de::DeserializeOwned + Send + Sync + Clone,
    V: Serialize + serde::de::DeserializeOwned + Send,
{
    let total = chains.iter().map(Vec::len).sum();
    let reused: Vec<Vec<Option<Stored<V>>>> = chains
        .iter()
        .map(|c| {
            c.iter()
                .map(|&i| checkpoint.and_then(|ck| ck.load_with_state(i, &points[i])))
                .collect()
        })
        .collect();
    observer.started(total, reused.iter().flatten().flatten().count());
    let per_chain: Vec<Result<Vec<NodeResult<V>>, CheckpointError>> = chains
        .par_iter()
        .zip(reused)
        .map(|(chain, old)| {
            let mut state: Option<S> = initial.cloned();
            let mut out = Vec::with_capacity(chain.len());
            for (&i, old) in chain.iter().zip(old) {
                if let Some((v, s)) = old {
                    state = s.and_then(|s| serde_json::from_value(s).ok());
                    observer.node_done(i);
                    out.push((i, Ok(v)));
                    continue;
                }
                let z = &points[i];
                let (r, next) = f(z, state.as_ref());
                let r = r.map_err(|e| Failure {
                    kind: e.kind(),
                    reason: e.to_string(),
                });
                if let (Ok(v), Some(c)) = (&r, checkpoint) {
                    let stored = next.as_ref().and_then(|s| serde_json::to_value(s).ok());
                    c.store_with_state(i, z, v, stored)?;
                }
                state = next;
                observer.node_done(i);
                out.push((i, r));
            }
            Ok(out)
        })
        .collect();
    observer.finished();
    let mut all = Vec::with_capacity(total);
    for c in per_chain {
        all.extend(c?);
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    struct Odd;
    impl Display for Odd {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("odd node")
        }
    }
    impl NodeError for Odd {
        fn kind(&self) -> String {
            "odd".into()
        }
    }

    struct Count(AtomicUsize, AtomicUsize);
    impl Observer for Count {
        fn started(&self, _total: usize, reused: usize) {
            self.1.store(reused, Ordering::SeqCst);
        }
        fn node_done(&self, _: usize) {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
    }

    /// Values in index order, failures with their kind, a resumed run reads what the
    /// first one stored and computes only the rest.
    #[test]
    fn evaluates_in_order_with_failures_and_resumes() {
        let points: Vec<Vec<f64>> = (0..6).map(|i| vec![i as f64]).collect();
        let f = |z: &[f64]| -> Result<Vec<f64>, Odd> {
            if z[0] as usize % 2 == 1 {
                Err(Odd)
            } else {
                Ok(vec![z[0] * z[0], -z[0]])
            }
        };
        let dir = std::env::temp_dir().join(format!("uq-eval-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let ck = Checkpoint::open(&dir, "d1", "{}").unwrap();
        let obs = Count(AtomicUsize::new(0), AtomicUsize::new(0));
        let r = evaluate(&points, &[4, 1, 0], 2, f, Some(&ck), &obs).unwrap();
        assert_eq!(r[0], (4, Ok(vec![16.0, -4.0])));
        assert_eq!(r[1].1.as_ref().unwrap_err().kind, "odd");
        assert_eq!(r[2], (0, Ok(vec![0.0, -0.0])));
        assert_eq!(obs.0.load(Ordering::SeqCst), 3);
        let computed = AtomicUsize::new(0);
        let g = |z: &[f64]| -> Result<Vec<f64>, Odd> {
            computed.fetch_add(1, Ordering::SeqCst);
            f(z)
        };
        let again = evaluate(&points, &[0, 1, 2, 4], 2, g, Some(&ck), &obs).unwrap();
        assert_eq!(again[3], (4, Ok(vec![16.0, -4.0])));
        assert_eq!(obs.1.load(Ordering::SeqCst), 2, "nodes 0 and 4 reused");
        assert_eq!(computed.load(Ordering::SeqCst), 2, "nodes 1 and 2 computed");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A chained evaluation hands each node its predecessor's state; a run resumed from
    /// a checkpoint of some of the nodes gives exactly the values of a run in one go.
    #[test]
    fn chained_state_survives_a_resume() {
        let points: Vec<Vec<f64>> = (0..7).map(|i| vec![i as f64]).collect();
        let chains = vec![vec![0, 1, 2, 3], vec![6, 5, 4]];
        // value: z + the number of predecessors seen along the chain
        let f = |z: &[f64], prev: Option<&usize>| -> (Result<Vec<f64>, Odd>, Option<usize>) {
            let k = prev.map_or(0, |k| k + 1);
            (Ok(vec![z[0] + 10.0 * k as f64]), Some(k))
        };
        let once = evaluate_chained(&points, &chains, f, None, None, &Silent).unwrap();
        let by_index = |r: &[NodeResult]| {
            let mut v: Vec<(usize, f64)> = r
                .iter()
                .map(|(i, x)| (*i, x.as_ref().unwrap()[0]))
                .collect();
            v.sort_by_key(|x| x.0);
            v
        };
        assert_eq!(by_index(&once)[3], (3, 33.0));
        assert_eq!(by_index(&once)[4], (4, 24.0));
        let dir = std::env::temp_dir().join(format!("uq-chain-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let ck = Checkpoint::open(&dir, "d", "{}").unwrap();
        let part = vec![vec![0, 1], vec![6]];
        evaluate_chained(&points, &part, f, None, Some(&ck), &Silent).unwrap();
        let resumed = evaluate_chained(&points, &chains, f, None, Some(&ck), &Silent).unwrap();
        assert_eq!(by_index(&resumed), by_index(&once));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
