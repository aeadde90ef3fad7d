//! Floquet multipliers from the transition matrices of the shooting segments, without
//! forming their product.
//!
//! The product P = A_m ... A_1 of m segment matrices can lose the small multipliers (and
//! with them, in unlucky cases, the stability verdict) to round-off: every entry of a
//! formed product carries an error of eps |A_m| ... |A_1|. The careful way is the
//! periodic Schur decomposition; this module uses its equivalent (Kressner, "The periodic
//! QR algorithm is a disguised QR algorithm", 2006): the eigenvalues of the block-cyclic
//! matrix
//!
//! ```text
//!     [ 0              A_m ]
//! C = [ A_1  0             ]      eig(C)^m = eig(A_m ... A_1),
//!     [      ...   0       ]
//!     [         A_{m-1}  0 ]
//! ```
//!
//! whose backward error is a perturbation of each factor on its own. Each multiplier
//! appears as m roots lambda with lambda^m = mu; the m-th powers are grouped back into n
//! multipliers.

use crate::eigen::eigenvalues;
use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix};

/// The eigenvalues of the product A_m ... A_1 of `factors` = [A_1, ..., A_m] (applied in
/// that order), each raised to the power `power` (2 for half-period shooting of a
/// symmetric orbit, else 1).
pub fn product_eigenvalues(factors: &[DMatrix<f64>], power: u32) -> Result<Vec<Complex<f64>>> {
    let m = factors.len();
    let Some(first) = factors.first() else {
        return Err(Error::InvalidArgument(
            "no factors for the Floquet multipliers".into(),
        ));
    };
    let n = first.nrows();
    if factors.iter().any(|a| a.nrows() != n || a.ncols() != n) {
        return Err(Error::InvalidArgument(
            "Floquet factors must be square and of one size".into(),
        ));
    }
    let mu: Vec<Complex<f64>> = if m == 1 {
        eigenvalues(first)?
    } else {
        let mut c = DMatrix::zeros(n * m, n * m);
        // block row j (0-based) holds A_j (0-based factor j-1) in block column j-1; row 0
        // holds the last factor in the last column.
        for (k, a) in factors.iter().enumerate() {
            let (row, col) = ((k + 1) % m, k);
            c.view_mut((row * n, col * n), (n, n)).copy_from(a);
        }
        let powers: Vec<Complex<f64>> = eigenvalues(&c)?
            .into_iter()
            .map(|l| l.powu(m as u32))
            .collect();
        group(powers, m)
    };
    Ok(mu.into_iter().map(|z| z.powu(power)).collect())
}

/// The eigenvalues of the product A_m ... A_1 of `factors` = [A_1, ..., A_m] (each raised
/// to `power`, as [`product_eigenvalues`]) for the transition matrices of a periodic
/// orbit's segments, with the trivial multiplier deflated: `velocities` = [v_1, ...,
/// v_m] are the velocities at the segments' starts, and A_k v_k = v_{k+1} (v_{m+1} =
/// v_1) on an exact orbit. With orthogonal Q_k whose first column is v_k / |v_k|, each
/// Q_{k+1}^T A_k Q_k is block upper triangular up to the orbit's error: its first entry
/// rho_k = |v_{k+1}| / |v_k| and its trailing block B_k. The trivial multiplier is the
/// product of the rho_k (1 up to the orbit's error), the others are those of the
/// product of the B_k. Where the multipliers spread over many orders of magnitude (an
/// orbit near a homoclinic one: 1e56, 1, 1e-190), the trivial eigenvalue of the whole
/// product is ill-conditioned (it came out as 2e-18 there, with the product of all
/// three right); deflated, it is exact by construction and the others come from a
/// product without its coupling to the flow direction. The first value returned is the
/// trivial one.
pub fn deflated_product_eigenvalues(
    factors: &[DMatrix<f64>],
    velocities: &[Vec<f64>],
    power: u32,
) -> Result<Vec<Complex<f64>>> {
    let m = factors.len();
    if velocities.len() != m || m == 0 {
        return Err(Error::InvalidArgument(format!(
            "{} velocities for {m} Floquet factors",
            velocities.len()
        )));
    }
    let n = factors[0].nrows();
    if n < 2 {
        return product_eigenvalues(factors, power);
    }
    let bases: Vec<DMatrix<f64>> = velocities.iter().map(|v| basis_with_first(v)).collect();
    let mut trivial = 1.0;
    let mut blocks = Vec::with_capacity(m);
    for (k, a) in factors.iter().enumerate() {
        let rotated = bases[(k + 1) % m].transpose() * a * &bases[k];
        trivial *= rotated[(0, 0)];
        blocks.push(rotated.view((1, 1), (n - 1, n - 1)).into_owned());
    }
    let mut mu = vec![Complex::new(trivial, 0.0).powu(power)];
    mu.extend(product_eigenvalues(&blocks, power)?);
    Ok(mu)
}

/// An orthogonal matrix whose first column is v / |v| (a Householder reflection; the
/// identity for v = 0).
fn basis_with_first(v: &[f64]) -> DMatrix<f64> {
    let n = v.len();
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm == 0.0 {
        return DMatrix::identity(n, n);
    }
    // H = I - 2 w w^T / (w^T w) with w = v / |v| - e_1 maps e_1 to v / |v|; the sign of
    // the first entry is flipped when that avoids cancellation (then H e_1 = -v / |v|,
    // and the first column is negated back).
    let sign = if v[0] > 0.0 { -1.0 } else { 1.0 };
    let mut w: Vec<f64> = v.iter().map(|x| sign * x / norm).collect();
    w[0] -= 1.0;
    let ww: f64 = w.iter().map(|x| x * x).sum();
    let mut h = DMatrix::identity(n, n);
    if ww > 0.0 {
        for i in 0..n {
            for j in 0..n {
                h[(i, j)] -= 2.0 * w[i] * w[j] / ww;
            }
        }
    }
    for i in 0..n {
        h[(i, 0)] *= sign;
    }
    h
}

/// Groups n m values into n clusters of m nearly equal values and returns each
/// cluster's mean (greedy nearest neighbours, largest magnitudes first).
fn group(mut values: Vec<Complex<f64>>, m: usize) -> Vec<Complex<f64>> {
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let mut used = vec![false; values.len()];
    let mut out = Vec::with_capacity(values.len() / m);
    for i in 0..values.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let mut others: Vec<usize> = (0..values.len()).filter(|&j| !used[j]).collect();
        others.sort_by(|&a, &b| {
            (values[a] - values[i])
                .norm()
                .total_cmp(&(values[b] - values[i]).norm())
        });
        let mut sum = values[i];
        for &j in others.iter().take(m - 1) {
            used[j] = true;
            sum += values[j];
        }
        out.push(sum / m as f64);
    }
    out
}

pub use crate::branch::{
    FOLD_PAIR_MEAN_TOL, FOLD_PAIR_SPLIT_TOL, is_fold_pair, trivial_multiplier, unit_pair_distances,
};

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
        v.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(a.im.total_cmp(&b.im)));
        v
    }

    /// The deflated product of factors with a known invariant direction: the trivial
    /// value first and exact, the others those of the product; the basis is orthogonal
    /// with the velocity first for either sign of its first entry.
    #[test]
    fn the_trivial_multiplier_is_deflated_exactly() {
        for v in [vec![3.0, -4.0, 0.0], vec![-1.0, 2.0, 2.0]] {
            let h = basis_with_first(&v);
            assert!((h.transpose() * &h - DMatrix::identity(3, 3)).abs().max() < 1e-15);
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((0..3).all(|i| (h[(i, 0)] - v[i] / norm).abs() < 1e-15));
        }
        // A_1 maps v_1 = (1, 0, 0) to v_2 = (0, 2, 0), A_2 maps v_2 back to v_1: the
        // product has eigenvalue 1 along v_1, and 1e30 and 1e-30 elsewhere.
        let a1 = DMatrix::from_row_slice(3, 3, &[0.0, 1e15, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1e-15]);
        let a2 = DMatrix::from_row_slice(3, 3, &[0.0, 0.5, 0.0, 1e15, 0.0, 0.0, 0.0, 0.0, 1e-15]);
        let velocities = [vec![1.0, 0.0, 0.0], vec![0.0, 2.0, 0.0]];
        let mu = deflated_product_eigenvalues(&[a1, a2], &velocities, 1).unwrap();
        assert!((mu[0] - 1.0).norm() < 1e-15, "{mu:?}");
        let mut rest: Vec<f64> = mu[1..].iter().map(|m| m.norm()).collect();
        rest.sort_by(f64::total_cmp);
        assert!(
            (rest[0] / 1e-30 - 1.0).abs() < 1e-12 && (rest[1] / 1e30 - 1.0).abs() < 1e-12,
            "{mu:?}"
        );
    }

    /// Factors with widely spread scales: the multipliers from the cyclic matrix keep the
    /// tiny ones to full relative accuracy, which the formed product does not.
    #[test]
    fn small_multipliers_survive_many_segments() {
        let d = |a: f64, b: f64| DMatrix::from_row_slice(2, 2, &[a, 0.0, 0.0, b]);
        let r = |t: f64| DMatrix::from_row_slice(2, 2, &[t.cos(), -t.sin(), t.sin(), t.cos()]);
        let factors = vec![d(1.0, 1e-8), d(1.0, 1e-8), d(1.0, 1e-8), d(1.0, 1e-8)];
        let mu = sorted(product_eigenvalues(&factors, 1).unwrap());
        assert!((mu[0] - 1.0).norm() < 1e-14);
        assert!((mu[1].re - 1e-32).abs() < 1e-44, "{}", mu[1]);
        // similarity-transformed factors leave the product's spectrum unchanged
        let q = r(0.7);
        let qi = q.transpose();
        let a1 = &q * d(2.0, 0.5) * &qi;
        let a2 = &q * d(0.25, 3.0) * &qi;
        let mu = sorted(product_eigenvalues(&[a1, a2], 2).unwrap());
        assert!(
            (mu[0] - 2.25).norm() < 1e-13 && (mu[1] - 0.25).norm() < 1e-13,
            "{mu:?}"
        );
    }

    /// A rotation pair: complex multipliers on the unit circle come back as a pair.
    #[test]
    fn complex_multipliers_are_recovered() {
        let t: f64 = 0.4;
        let rot = DMatrix::from_row_slice(2, 2, &[t.cos(), -t.sin(), t.sin(), t.cos()]) * 0.9;
        let mu = product_eigenvalues(&[rot.clone(), rot.clone(), rot], 1).unwrap();
        for z in &mu {
            assert!((z.norm() - 0.729).abs() < 1e-14);
            assert!((z.arg().abs() - 1.2).abs() < 1e-13, "{z}");
        }
        assert!(mu[0].im * mu[1].im < 0.0);
        let (i, one) =
            trivial_multiplier(&[Complex::new(0.3, 0.0), Complex::new(0.999, 0.0)]).unwrap();
        assert_eq!((i, one.re), (1, 0.999));
    }
}
