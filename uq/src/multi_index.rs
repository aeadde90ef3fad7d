//! Multi-index sets for polynomial chaos bases: total degree |alpha| <= N and tensor
//! max_i alpha_i <= N, in graded order (alpha = 0 first). Shared by collocation and Galerkin.

/// All alpha in N^d with sum alpha_i <= n, graded by total degree.
pub fn total_degree(d: usize, n: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    for deg in 0..=n {
        let mut cur = vec![0; d];
        compositions(d, deg, 0, &mut cur, &mut out);
    }
    out
}

fn compositions(d: usize, left: usize, i: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    if d == 0 {
        if left == 0 {
            out.push(Vec::new());
        }
        return;
    }
    if i == d - 1 {
        cur[i] = left;
        out.push(cur.clone());
        return;
    }
    for k in (0..=left).rev() {
        cur[i] = k;
        compositions(d, left - k, i + 1, cur, out);
    }
    cur[i] = 0;
}

/// All alpha in N^d with max alpha_i <= n, graded by total degree.
pub fn tensor(d: usize, n: usize) -> Vec<Vec<usize>> {
    total_degree(d, n * d)
        .into_iter()
        .filter(|a| a.iter().all(|&k| k <= n))
        .collect()
}

/// All alpha with alpha_i <= caps_i (an anisotropic tensor set), the last index
/// fastest.
pub fn tensor_capped(caps: &[usize]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::with_capacity(caps.len())];
    for &c in caps {
        out = out
            .into_iter()
            .flat_map(|a| {
                (0..=c).map(move |k| {
                    let mut b = a.clone();
                    b.push(k);
                    b
                })
            })
            .collect();
    }
    out
}

/// Binomial coefficient C(n, k) as f64.
pub fn binomial(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_closed_forms() {
        // |total degree set| = C(n + d, d): 35 for n = 4, d = 3 (the paper's gPC basis)
        assert_eq!(total_degree(3, 4).len(), 35);
        for d in 1..=4 {
            for n in 0..=5 {
                assert_eq!(total_degree(d, n).len() as f64, binomial(n + d, d));
                assert_eq!(tensor(d, n).len(), (n + 1).pow(d as u32));
                assert_eq!(tensor_capped(&vec![n; d]).len(), (n + 1).pow(d as u32));
            }
        }
        let t = total_degree(2, 2);
        assert_eq!(t[0], vec![0, 0]);
        assert!(
            t.windows(2)
                .all(|w| w[0].iter().sum::<usize>() <= w[1].iter().sum::<usize>())
        );
        let mut dedup = t.clone();
        dedup.sort();
        dedup.dedup();
        assert_eq!(dedup.len(), t.len());
    }
}
