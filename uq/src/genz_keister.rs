//! The nested Genz-Keister rules for the standard normal weight: 1, 3, 9, 19 and 35 nodes,
//! each containing the previous one, exact for polynomials of degree 1, 5, 15, 29 and 51
//! (A. Genz and B. D. Keister, "Fully symmetric interpolatory rules for multiple
//! integrals over infinite regions with Gaussian weight", J. Comput. Appl. Math. 71, 1996).
//!
//! Each rule adds p symmetric nodes to the previous rule's n, the roots of the even
//! polynomial q of degree p with E[P(x) q(x) x^(2k+1)] = 0 for k < p/2 (P the previous
//! nodes' polynomial), which makes it exact to degree n + 2p - 1 (n + 2p by symmetry).
//! The table below is that construction carried out in 120-digit arithmetic by
//! `tools/genz_keister.py` (mpmath) and rounded to 17 digits: computing it in f64 at run
//! time would lose the digits to the moment matrices' conditioning. The tests check
//! every rule's exactness and the nesting.

use crate::hermite::Rule1d;

/// The number of levels (rules) available.
pub const LEVELS: usize = 5;

/// The nonnegative nodes and their weights of each level; the rules are symmetric.
/// Seventeen digits, so that the printed values round-trip to the nearest f64.
#[allow(clippy::excessive_precision)]
const HALF_RULES: [&[(f64, f64)]; LEVELS] = [
    &[(0.0, 1.0)],
    &[
        (0.0, 0.66666666666666667),
        (1.7320508075688773, 0.16666666666666667),
    ],
    &[
        (0.0, 0.25396825396825397),
        (7.4109534999454084e-1, 0.27007432957793787),
        (1.7320508075688773, 0.094850948509485095),
        (2.8612795760570581, 0.0079963254708935328),
        (4.1849560176727319, 9.4269457556517489e-5),
    ],
    &[
        (0.0, 0.30346719985420587),
        (7.4109534999454084e-1, 0.20832499164960888),
        (1.230423634027306, 0.061151730125247677),
        (1.7320508075688773, 0.064096054686807589),
        (2.5960831150492022, 0.018085234254798453),
        (2.8612795760570581, -0.0063372247933737359),
        (3.2053337944991945, 0.0028848804365067513),
        (4.1849560176727319, 6.0123369459847818e-5),
        (5.1870160399136561, 6.0948087314689835e-7),
        (6.36339449433637, 8.6296846022298858e-10),
    ],
    &[
        (0.0, 0.00051489450806878429),
        (2.4899229757996061e-1, 0.19176011588804443),
        (7.4109534999454084e-1, 0.14807083115521601),
        (1.230423634027306, 0.092364726716986306),
        (1.7320508075688773, 0.045273685465150516),
        (2.2336260616769417, 0.015673473751851152),
        (2.5960831150492022, 0.0031554462691875638),
        (2.8612795760570581, 0.0023113452403522101),
        (3.2053337944991945, 0.00081895392750226491),
        (3.6353185190372782, 0.00027524214116785157),
        (4.1849560176727319, 3.57293481989751e-5),
        (4.7364330859522971, 2.734220680118783e-6),
        (5.1870160399136561, 2.4676421345798079e-7),
        (5.6981777684881096, 2.1394194479561106e-8),
        (6.36339449433637, 4.6011760348656187e-10),
        (7.1221067008046167, 3.0972223576063162e-12),
        (7.9807717985905609, 5.4500412650636899e-15),
        (9.0169397898903025, 1.0541326582333341e-18),
    ],
];

/// The polynomial degree to which the rule of `level` is exact.
pub fn degree(level: usize) -> usize {
    [1, 5, 15, 29, 51][level]
}

/// The number of nodes of the rule of `level`.
pub fn size(level: usize) -> usize {
    2 * HALF_RULES[level].len() - 1
}

/// The Genz-Keister rule of `level` (0 to [`LEVELS`] - 1), nodes ascending, weights
/// summing to 1 (the level-3 rule has two negative weights).
pub fn genz_keister(level: usize) -> Rule1d {
    assert!(
        level < LEVELS,
        "Genz-Keister rules exist for levels 0 to {}",
        LEVELS - 1
    );
    let half = HALF_RULES[level];
    let mut pairs: Vec<(f64, f64)> = half.iter().rev().map(|&(x, w)| (-x, w)).collect();
    pairs.pop(); // the origin, once
    pairs.extend_from_slice(half);
    let (nodes, weights) = pairs.into_iter().unzip();
    Rule1d { nodes, weights }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hermite::normal_moment;

    /// Exact for every monomial up to the rule's degree (relative to the sum of the
    /// terms' magnitudes, 1e-13: the table's 17 digits), and not for the next even one.
    #[test]
    fn rules_are_exact_to_their_degree_and_no_further() {
        for level in 0..LEVELS {
            let r = genz_keister(level);
            assert_eq!(r.nodes.len(), size(level));
            assert!(r.nodes.windows(2).all(|w| w[0] < w[1]));
            let deg = degree(level);
            for k in 0..=deg + 1 {
                let q: f64 = r.integrate(|x| x.powi(k as i32));
                let scale: f64 = r
                    .nodes
                    .iter()
                    .zip(&r.weights)
                    .map(|(x, w)| (w * x.powi(k as i32)).abs())
                    .sum();
                let err = (q - normal_moment(k)).abs();
                if k <= deg {
                    assert!(err <= 1e-13 * scale.max(1.0), "level {level}, x^{k}: {q}");
                } else {
                    assert!(
                        // the 35-point rule's error at degree 52 is 6.4e-8 relative
                        err > 1e-9 * normal_moment(k),
                        "level {level} exact at degree {k}"
                    );
                }
            }
        }
    }

    /// Each rule contains the previous one's nodes (bit for bit: one table), and the
    /// published nodes of the 9-point rule (Genz and Keister 1996, Table 1).
    #[test]
    fn rules_are_nested() {
        for level in 1..LEVELS {
            let (small, big) = (genz_keister(level - 1), genz_keister(level));
            for x in &small.nodes {
                assert!(big.nodes.contains(x), "level {level} lacks {x}");
            }
        }
        let r = genz_keister(2);
        let published = [
            0.0,
            0.741095349994541,
            1.732050807568877,
            2.861279576057058,
            4.184956017672732,
        ];
        for (x, p) in r.nodes[4..].iter().zip(published) {
            assert!((x - p).abs() < 1e-14, "{x} vs {p}");
        }
    }
}
