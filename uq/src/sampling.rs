//! Sample points for Monte Carlo and quasi-Monte Carlo, as standard normal vectors.
//!
//! Monte Carlo: a PCG64 generator per sample, seeded from (seed, sample index), so a
//! sample does not depend on the order or thread in which samples are drawn.
//! Quasi-Monte Carlo: the Sobol sequence with Joe and Kuo's D6 direction numbers (the
//! `sobol` crate), without its first point (the origin, which maps to -infinity), mapped
//! to normals by the inverse CDF; optionally randomized by a Cranley-Patterson shift
//! (u + s mod 1, s uniform) so that independent replicates give an error bar.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use sobol::Sobol;
use sobol::params::JoeKuoD6;
use statrs::distribution::{ContinuousCDF, Normal};

/// A uniform number in the open interval (0, 1) from 53 random bits.
fn open_uniform(rng: &mut Pcg64) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
}

fn generator(seed: u64, stream: u64) -> Pcg64 {
    // SplitMix64 finalizer of (seed, stream): well-separated seeds for neighbouring indices.
    let mut x = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    Pcg64::seed_from_u64(x ^ (x >> 31))
}

fn inverse_normal(u: f64) -> f64 {
    Normal::standard().inverse_cdf(u)
}

/// `count` standard normal vectors of dimension d for Monte Carlo.
pub fn monte_carlo(d: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    (0..count)
        .map(|i| {
            let mut rng = generator(seed, i as u64);
            (0..d)
                .map(|_| inverse_normal(open_uniform(&mut rng)))
                .collect()
        })
        .collect()
}

/// The first `count` points of the d-dimensional Sobol sequence after the origin, in
/// [0, 1)^d.
pub fn sobol_uniform(d: usize, count: usize) -> Vec<Vec<f64>> {
    let params = JoeKuoD6::minimal();
    Sobol::<f64>::new(d, &params).skip(1).take(count).collect()
}

/// Sobol points mapped to standard normals; `shift` (in [0, 1)^d) randomizes them.
pub fn sobol_normal(d: usize, count: usize, shift: Option<&[f64]>) -> Vec<Vec<f64>> {
    sobol_uniform(d, count)
        .into_iter()
        .map(|u| {
            u.iter()
                .enumerate()
                .map(|(k, &x)| {
                    let y = match shift {
                        Some(s) => (x + s[k]).fract(),
                        None => x,
                    };
                    // keep away from 0 and 1 (a shifted point can land on 0)
                    inverse_normal(y.clamp(1e-16, 1.0 - 1e-16))
                })
                .collect()
        })
        .collect()
}

/// A random shift for replicate r of a randomized QMC estimate.
pub fn random_shift(d: usize, seed: u64, replicate: u64) -> Vec<f64> {
    let mut rng = generator(seed ^ 0x05EE_D0F5_B1F7, replicate);
    (0..d).map(|_| open_uniform(&mut rng)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first points of the 3-D Sobol sequence (Joe-Kuo direction numbers; the
    /// published values, e.g. Joe and Kuo's tables and scipy's unscrambled Sobol).
    #[test]
    fn sobol_matches_published_points() {
        let expected = [
            [0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25],
            [0.25, 0.75, 0.75],
            [0.375, 0.375, 0.625],
            [0.875, 0.875, 0.125],
            [0.625, 0.125, 0.875],
            [0.125, 0.625, 0.375],
        ];
        let pts = sobol_uniform(3, 7);
        for (p, e) in pts.iter().zip(&expected) {
            assert_eq!(p.as_slice(), e.as_slice());
        }
    }

    #[test]
    fn monte_carlo_is_reproducible_and_normal() {
        let a = monte_carlo(2, 4000, 7);
        assert_eq!(a, monte_carlo(2, 4000, 7));
        assert_ne!(a, monte_carlo(2, 4000, 8));
        // the first samples do not depend on how many are drawn
        assert_eq!(monte_carlo(2, 10, 7)[..], a[..10]);
        // mean 0 and variance 1 within 4 standard errors (1/sqrt(M), sqrt(2/M))
        let m = a.len() as f64;
        for k in 0..2 {
            let mean: f64 = a.iter().map(|z| z[k]).sum::<f64>() / m;
            let var: f64 = a.iter().map(|z| (z[k] - mean).powi(2)).sum::<f64>() / (m - 1.0);
            assert!(mean.abs() < 4.0 / m.sqrt(), "{mean}");
            assert!((var - 1.0).abs() < 4.0 * (2.0 / m).sqrt(), "{var}");
        }
    }

    #[test]
    fn shifted_sobol_stays_finite() {
        let s = random_shift(3, 1, 0);
        for z in sobol_normal(3, 512, Some(&s)) {
            assert!(z.iter().all(|x| x.is_finite()));
        }
    }
}
