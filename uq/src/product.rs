//! Galerkin products: the projection of "multiply by Z_i" onto a Hermite chaos basis, the
//! building block of intrusive (Galerkin) polynomial chaos for terms linear in a random
//! input.

use crate::chaos::basis_norm;
use crate::hermite::triple_product;
use nalgebra::DMatrix;

/// M_i with (M_i)_{kj} = E[Z_i Psi_j Psi_k] / gamma_k: the Galerkin projection of
/// "multiply by Z_i" on the basis `indices`.
pub fn multiplication_matrix(indices: &[Vec<usize>], i: usize) -> DMatrix<f64> {
    let k = indices.len();
    let mut m = DMatrix::zeros(k, k);
    for (row, ak) in indices.iter().enumerate() {
        for (col, aj) in indices.iter().enumerate() {
            let others_equal = ak
                .iter()
                .zip(aj)
                .enumerate()
                .all(|(l, (a, b))| l == i || a == b);
            if others_equal {
                let t = triple_product(1, aj[i], ak[i]);
                if t != 0.0 {
                    // the other coordinates contribute prod_l alpha_l! = gamma_k / alpha_k[i]!
                    let rest: f64 = basis_norm(ak) / basis_norm(&[ak[i]]);
                    m[(row, col)] = t * rest / basis_norm(ak);
                }
            }
        }
    }
    m
}
