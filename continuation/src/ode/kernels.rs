//! The integrator's short dense loops, compiled twice and chosen at run time: once for
//! the target's baseline (SSE2 on x86-64) and once with AVX2, used when the CPU has it.
//! One portable binary so gets the 4-lane loops a build for the building CPU would. The
//! stage combinations are inlined into `Dop853::try_step` and `error_norm`, which are
//! dispatched as a whole (one test per step, and the loops stay inlined); the
//! variational products are dispatched here.
//!
//! Every kernel is element-wise (the same operations on each component, in the same
//! order), so both versions give the same bits: vector lanes round as scalars do, and
//! Rust never fuses a multiply and an add on its own.

/// Whether the CPU has AVX2 (std caches the detection).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// A Runge-Kutta stage's argument: out = y + sum_j (h a_j) k_j over the nonzero a_j,
/// left to right. Inlined into the integrator's dispatched step (`Dop853::try_step`).
#[inline(always)]
pub(crate) fn stage(out: &mut [f64], y: &[f64], k: &[Vec<f64>], a: &[f64], h: f64) {
    out.copy_from_slice(y);
    for (a, kj) in a.iter().zip(k) {
        if *a != 0.0 {
            let c = h * a;
            for (o, k) in out.iter_mut().zip(kj) {
                *o += c * k;
            }
        }
    }
}

/// out = sum_j c_j k_j[..out.len()] over the nonzero c_j, left to right, from zero.
/// Inlined into the dispatched error norm (`Dop853::error_norm`).
#[inline(always)]
pub(crate) fn combination(out: &mut [f64], k: &[Vec<f64>], c: &[f64]) {
    out.fill(0.0);
    for (c, kj) in c.iter().zip(k) {
        if *c != 0.0 {
            for (o, k) in out.iter_mut().zip(kj) {
                *o += c * k;
            }
        }
    }
}

/// The variational products of a system of dimension N: dphi = J Phi and
/// ds = df/dp + J s, with J and Phi column-major N x N, with AVX2 where the CPU has it.
/// Loops of constant length, which the compiler unrolls (nalgebra's general gemm costs
/// more in its set-up than a 4 x 4 product does).
pub(crate) fn variational_products<const N: usize>(
    jac: &[f64],
    fp: &[f64],
    phi: &[f64],
    s: &[f64],
    dphi: &mut [f64],
    ds: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2, detected just above.
        return unsafe { variational_products_avx2::<N>(jac, fp, phi, s, dphi, ds) };
    }
    variational_products_body::<N>(jac, fp, phi, s, dphi, ds)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn variational_products_avx2<const N: usize>(
    jac: &[f64],
    fp: &[f64],
    phi: &[f64],
    s: &[f64],
    dphi: &mut [f64],
    ds: &mut [f64],
) {
    variational_products_body::<N>(jac, fp, phi, s, dphi, ds)
}

#[inline(always)]
fn variational_products_body<const N: usize>(
    jac: &[f64],
    fp: &[f64],
    phi: &[f64],
    s: &[f64],
    dphi: &mut [f64],
    ds: &mut [f64],
) {
    let (jac, phi, dphi) = (&jac[..N * N], &phi[..N * N], &mut dphi[..N * N]);
    for (col, out_col) in phi.chunks_exact(N).zip(dphi.chunks_exact_mut(N)) {
        let mut out = [0.0; N];
        for (k, &pk) in col.iter().enumerate() {
            let jk = &jac[k * N..(k + 1) * N];
            for r in 0..N {
                out[r] += jk[r] * pk;
            }
        }
        out_col.copy_from_slice(&out);
    }
    let mut out = [0.0; N];
    out.copy_from_slice(&fp[..N]);
    for (k, &sk) in s[..N].iter().enumerate() {
        let jk = &jac[k * N..(k + 1) * N];
        for r in 0..N {
            out[r] += jk[r] * sk;
        }
    }
    ds[..N].copy_from_slice(&out);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_skips_zero_coefficients_and_adds_left_to_right() {
        let k = vec![vec![1.0, 2.0], vec![f64::NAN, f64::NAN], vec![3.0, -1.0]];
        let mut out = [0.0; 2];
        stage(&mut out, &[10.0, 20.0], &k, &[0.5, 0.0, 2.0], 0.1);
        assert_eq!(
            out,
            [10.0 + 0.05 * 1.0 + 0.2 * 3.0, 20.0 + 0.05 * 2.0 - 0.2]
        );
        combination(&mut out, &k, &[0.0, 0.0, 2.0]);
        assert_eq!(out, [6.0, -2.0]);
    }

    #[test]
    fn variational_products_are_the_matrix_products() {
        // J = [[1, 2], [3, 4]] column-major, Phi = I, s = (1, 1), df/dp = (0.5, 0).
        let jac = [1.0, 3.0, 2.0, 4.0];
        let (mut dphi, mut ds) = ([0.0; 4], [0.0; 2]);
        variational_products::<2>(
            &jac,
            &[0.5, 0.0],
            &[1.0, 0.0, 0.0, 1.0],
            &[1.0, 1.0],
            &mut dphi,
            &mut ds,
        );
        assert_eq!(dphi, jac);
        assert_eq!(ds, [3.5, 7.0]);
    }
}
