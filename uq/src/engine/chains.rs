//! Chains of nearby nodes, for functions that are cheaper from a neighbour's result (a
//! warm start). The nodes are ordered along a nearest-neighbour tour and cut into chains;
//! a chain is evaluated in order, each node seeing its predecessor's state, and chains
//! are evaluated in parallel. The chains depend only on the nodes, never on threads,
//! shards or a resumed checkpoint, so every node's result is the same in all of them.

/// Nodes per chain at most: each chain's first node has no predecessor (a cold start),
/// so longer chains save more; the parallel evaluation needs several chains per core.
pub const CHAIN_LENGTH: usize = 48;

/// A step between consecutive nodes longer than this (Euclidean, in the nodes'
/// coordinates) starts a new chain: a neighbour that far away is no better than none.
pub const MAX_STEP: f64 = 3.0;

/// Above this many nodes the tour follows a Morton (Z-order) curve instead of the
/// greedy nearest neighbour, whose cost grows as the square of the count.
pub const GREEDY_LIMIT: usize = 8192;

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// A tour through all nodes: greedy nearest neighbour from the node nearest the origin
/// (ties to the lower index), or a Morton order for many nodes.
pub fn tour(points: &[Vec<f64>]) -> Vec<usize> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    if n > GREEDY_LIMIT {
        return morton_order(points);
    }
    let origin = vec![0.0; points[0].len()];
    let mut visited = vec![false; n];
    let mut cur = (0..n)
        .min_by(|&a, &b| {
            distance(&points[a], &origin)
                .total_cmp(&distance(&points[b], &origin))
                .then(a.cmp(&b))
        })
        .expect("at least one node");
    let mut order = Vec::with_capacity(n);
    for _ in 0..n {
        visited[cur] = true;
        order.push(cur);
        let mut best: Option<(f64, usize)> = None;
        for (j, p) in points.iter().enumerate() {
            if !visited[j] {
                let d = distance(&points[cur], p);
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, j));
                }
            }
        }
        match best {
            Some((_, j)) => cur = j,
            None => break,
        }
    }
    order
}

/// The nodes sorted by the Morton code of their coordinates quantized on [-8, 8].
fn morton_order(points: &[Vec<f64>]) -> Vec<usize> {
    let dim = points[0].len().max(1);
    let bits = (63 / dim).min(16) as u32;
    let code = |p: &[f64]| -> u64 {
        let q: Vec<u64> = p
            .iter()
            .map(|x| {
                let t = ((x.clamp(-8.0, 8.0) + 8.0) / 16.0 * ((1u64 << bits) - 1) as f64).round();
                t as u64
            })
            .collect();
        let mut c = 0u64;
        for b in (0..bits).rev() {
            for qi in &q {
                c = (c << 1) | ((qi >> b) & 1);
            }
        }
        c
    };
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by_key(|&i| (code(&points[i]), i));
    idx
}

/// The chains: the tour cut after every `length` nodes and at every step longer than
/// `max_step`.
pub fn chains(points: &[Vec<f64>], length: usize, max_step: f64) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut cur: Vec<usize> = Vec::new();
    for i in tour(points) {
        let jump = cur
            .last()
            .is_some_and(|&last| distance(&points[last], &points[i]) > max_step);
        if cur.len() >= length.max(1) || jump {
            out.push(std::mem::take(&mut cur));
        }
        cur.push(i);
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// The default chains of a plan's nodes ([`CHAIN_LENGTH`], [`MAX_STEP`]).
pub fn default_chains(points: &[Vec<f64>]) -> Vec<Vec<usize>> {
    chains(points, CHAIN_LENGTH, MAX_STEP)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every node exactly once; chains no longer than asked; on a line of nodes given out
    /// of order the tour walks the line from the node nearest the origin.
    #[test]
    fn chains_cover_every_node_once_and_follow_neighbours() {
        let xs = [0.3, -2.0, 1.1, -0.1, 2.4, 0.7, -1.2];
        let points: Vec<Vec<f64>> = xs.iter().map(|&x| vec![x]).collect();
        let t = tour(&points);
        let walked: Vec<f64> = t.iter().map(|&i| xs[i]).collect();
        assert_eq!(walked, vec![-0.1, 0.3, 0.7, 1.1, 2.4, -1.2, -2.0]);
        let c = chains(&points, 3, 10.0);
        assert_eq!(c.iter().map(Vec::len).collect::<Vec<_>>(), vec![3, 3, 1]);
        // the jump from 2.4 back to -1.2 (3.6) starts a chain
        let c = chains(&points, 10, 2.0);
        assert_eq!(c.len(), 2);
        let mut all: Vec<usize> = c.concat();
        all.sort();
        assert_eq!(all, (0..7).collect::<Vec<_>>());
        let many: Vec<Vec<f64>> = (0..10_000)
            .map(|i| vec![(i as f64).sin() * 3.0, (i as f64 * 0.37).cos()])
            .collect();
        let mut m = tour(&many);
        m.sort();
        assert_eq!(m, (0..10_000).collect::<Vec<_>>());
    }
}
