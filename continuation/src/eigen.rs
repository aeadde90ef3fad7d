//! Eigenvalues and eigenvectors of a real square matrix, by faer's real Schur-based
//! eigensolver (nalgebra gives eigenvalues of general matrices but no eigenvectors).

use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix};

/// An eigenvalue or multiplier z counts as real when |Im z| <= REAL_TOL (1 + |z|): the
/// one tolerance of the crate (Hopf location, Hopf detection on a branch, period
/// doubling and Neimark-Sacker tests). Eigensolvers return a real eigenvalue with an
/// imaginary part at rounding level, 1e-14 relative or so; a genuine complex pair of a
/// Hopf point has |Im| = omega, far above.
pub const REAL_TOL: f64 = 1e-9;

/// Whether `z` counts as real (see [`REAL_TOL`]).
pub fn is_real(z: &Complex<f64>) -> bool {
    z.im.abs() <= REAL_TOL * (1.0 + z.norm())
}

/// One eigenvalue with its right eigenvector (unit 2-norm).
#[derive(Debug, Clone, PartialEq)]
pub struct EigenPair {
    /// The eigenvalue.
    pub value: Complex<f64>,
    /// Its right eigenvector.
    pub vector: Vec<Complex<f64>>,
}

fn to_faer(m: &DMatrix<f64>) -> faer::Mat<f64> {
    faer::Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// The eigenvalues of a real square matrix.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let n = m.nrows();
    to_faer(m)
        .eigenvalues()
        .map(|v| v.into_iter().map(|c| Complex::new(c.re, c.im)).collect())
        .map_err(|_| Error::EigenFailed { n })
}

/// The eigenvalues of a real square matrix by LAPACK's dgeev (nalgebra-lapack): a second,
/// independent implementation for cross-checks (feature `lapack`).
#[cfg(feature = "lapack")]
pub fn eigenvalues_lapack(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let n = m.nrows();
    let e = nalgebra_lapack::Eigen::new(m.clone(), false, false).ok_or(Error::EigenFailed { n })?;
    Ok(e.eigenvalues_re
        .iter()
        .zip(e.eigenvalues_im.iter())
        .map(|(re, im)| Complex::new(*re, *im))
        .collect())
}

/// The eigenvalues and right eigenvectors of a real square matrix.
pub fn eigenpairs(m: &DMatrix<f64>) -> Result<Vec<EigenPair>> {
    let n = m.nrows();
    let evd = to_faer(m).eigen().map_err(|_| Error::EigenFailed { n })?;
    let (s, u) = (evd.S(), evd.U());
    Ok((0..n)
        .map(|k| {
            let mut vector: Vec<Complex<f64>> = (0..n)
                .map(|i| Complex::new(u[(i, k)].re, u[(i, k)].im))
                .collect();
            let norm = vector.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 {
                vector.iter_mut().for_each(|c| *c /= norm);
            }
            let v = s.column_vector()[k];
            EigenPair {
                value: Complex::new(v.re, v.im),
                vector,
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// faer and LAPACK agree on the spectrum of a nonsymmetric matrix with a complex pair
    /// and widely spread magnitudes (to 1e-12 of the spectral radius).
    #[cfg(feature = "lapack")]
    #[test]
    fn faer_and_lapack_agree() {
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -73.46, 8779.0, -144.8, 0.0, -466.2,
                -333.1, 0.0, -139.95,
            ],
        );
        let sort = |mut v: Vec<Complex<f64>>| {
            v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
            v
        };
        let (a, b) = (
            sort(eigenvalues(&m).unwrap()),
            sort(eigenvalues_lapack(&m).unwrap()),
        );
        let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).norm() < 1e-12 * scale, "{x} vs {y}");
        }
    }

    /// A rotation-dilation block has eigenvalues a +- i b; the eigenpairs satisfy
    /// M v = lambda v to round-off.
    #[test]
    fn eigenpairs_satisfy_definition() {
        let m = DMatrix::from_row_slice(3, 3, &[0.5, -2.0, 0.0, 2.0, 0.5, 0.0, 1.0, 1.0, -3.0]);
        let mut vals = eigenvalues(&m).unwrap();
        vals.sort_by(|a, b| a.im.total_cmp(&b.im));
        assert!((vals[0] - Complex::new(0.5, -2.0)).norm() < 1e-14);
        assert!((vals[2] - Complex::new(0.5, 2.0)).norm() < 1e-14);
        for pair in eigenpairs(&m).unwrap() {
            let mc = m.map(|x| Complex::new(x, 0.0));
            let v = nalgebra::DVector::from_vec(pair.vector.clone());
            let res = (&mc * &v - &v * pair.value).norm();
            assert!(res < 1e-13, "residual {res}");
        }
    }
}
