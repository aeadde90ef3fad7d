//! Sample points for Monte Carlo and quasi-Monte Carlo, as standard normal vectors.
//!
//! Monte Carlo: a PCG64 generator per sample, seeded from (seed, sample index), so a
//! sample does not depend on the order or thread in which samples are drawn.
//! Quasi-Monte Carlo: the Sobol sequence with Joe and Kuo's D6 direction numbers (the
//! `sobol` crate), mapped to normals by the inverse CDF, either
//! - plain: without its first point (the origin, which maps to -infinity), the paper's
//!   way; any count;
//! - scrambled (the default of the studies): every point from the origin, each
//!   dimension's 32 digits scrambled by a nested uniform (Owen) scramble, here the
//!   hash-based one of Burley (2020, "Practical hash-based Owen scrambling", JCGT 9(4)),
//!   with the digits beyond the 32nd filled uniformly at random. Independent scrambles
//!   are independent replicates, whose spread gives the standard error. An Owen scramble
//!   keeps the net property, so 2^m points stay balanced (every elementary interval of
//!   volume 2^-m holds one point), which a random shift does not; counts should be
//!   powers of two.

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
    monte_carlo_range(d, 0, count, seed)
}

/// Standard normal vectors `start..start + count` of the stream [`monte_carlo`] draws
/// from `seed` (vector i depends on (seed, i) only).
pub fn monte_carlo_range(d: usize, start: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    (start..start + count)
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

/// The plain Sobol points (after the origin) mapped to standard normals.
pub fn sobol_normal(d: usize, count: usize) -> Vec<Vec<f64>> {
    sobol_uniform(d, count)
        .into_iter()
        .map(|u| u.iter().map(|&x| inverse_normal(x)).collect())
        .collect()
}

fn reverse_hash(x: u32, seed: u32) -> u32 {
    // Burley's improved Laine-Karras hash: each output bit depends only on the input
    // bits at and below it, so in reversed bit order it permutes the digits nested
    // uniform scrambling permutes
    let mut x = x ^ x.wrapping_mul(0x3d20_adea);
    x = x.wrapping_add(seed);
    x = x.wrapping_mul((seed >> 16) | 1);
    x ^= x.wrapping_mul(0x0552_6c56);
    x ^ x.wrapping_mul(0x53a2_2864)
}

/// The nested uniform (Owen) scramble of the 32-digit binary fraction x / 2^32.
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    reverse_hash(x.reverse_bits(), seed).reverse_bits()
}

/// `count` points of the d-dimensional Sobol sequence from the origin, Owen-scrambled
/// with the scramble `replicate` of `seed`, in the open cube (0, 1)^d.
pub fn sobol_scrambled(d: usize, count: usize, seed: u64, replicate: u64) -> Vec<Vec<f64>> {
    let params = JoeKuoD6::minimal();
    let mut rng = generator(seed ^ 0x05EE_D0F5_B1F7, replicate);
    let seeds: Vec<u32> = (0..d).map(|_| (rng.next_u64() >> 32) as u32).collect();
    let two32 = 4_294_967_296.0;
    Sobol::<f64>::new(d, &params)
        .take(count)
        .map(|p| {
            p.iter()
                .zip(&seeds)
                .map(|(&x, &s)| {
                    // Sobol coordinates are 32-digit binary fractions, exact in f64
                    let digits = (x * two32) as u32;
                    (owen_scramble(digits, s) as f64 + open_uniform(&mut rng)) / two32
                })
                .collect()
        })
        .collect()
}

/// [`sobol_scrambled`] mapped to standard normals.
pub fn sobol_scrambled_normal(d: usize, count: usize, seed: u64, replicate: u64) -> Vec<Vec<f64>> {
    sobol_scrambled(d, count, seed, replicate)
        .into_iter()
        .map(|u| u.iter().map(|&x| inverse_normal(x)).collect())
        .collect()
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

    /// Scrambled 2^8 points keep the (0, 8, 2)-net property of the first two Sobol
    /// coordinates: every elementary box of area 2^-8 holds exactly one point; two
    /// scrambles differ; and every point maps to a finite normal.
    #[test]
    fn owen_scrambling_keeps_the_net() {
        let m = 8;
        let n = 1usize << m;
        let a = sobol_scrambled(2, n, 5, 0);
        assert_ne!(a, sobol_scrambled(2, n, 5, 1));
        for k in 0..=m {
            let (bx, by) = (1usize << k, 1usize << (m - k));
            let mut count = vec![0; n];
            for p in &a {
                let (i, j) = ((p[0] * bx as f64) as usize, (p[1] * by as f64) as usize);
                count[i * by + j] += 1;
            }
            assert!(count.iter().all(|&c| c == 1), "boxes {bx} x {by}");
        }
        for z in sobol_scrambled_normal(3, 512, 1, 0) {
            assert!(z.iter().all(|x| x.is_finite()));
        }
    }

    /// Why the studies scramble powers of two. The plain one-dimensional Sobol points
    /// after the origin (van der Corput's in Gray-code order) mapped to a standard
    /// normal have a sample variance of 0.954 at 250 points and 0.988 at 256 (in natural
    /// order, 0.949 and 0.996: the same bias); the mean over 64 scrambled replicates of
    /// 256 points from the origin, with the divisor M of a net, is within 3 standard
    /// errors of 1.
    #[test]
    fn powers_of_two_are_balanced() {
        let var = |z: &[Vec<f64>]| {
            crate::estimators::sample_stats(&z.iter().map(|p| p[0]).collect::<Vec<_>>()).variance
        };
        // the plain sequence after the origin is biased low at the paper's count
        assert!((var(&sobol_normal(1, 250)) - 0.9536).abs() < 1e-4);
        assert!((var(&sobol_normal(1, 256)) - 0.9878).abs() < 1e-4);
        // with the divisor M - 1 the mean is 1.0063 +- 0.0017, 1/(M - 1) too high
        let net_var = |z: &[Vec<f64>]| {
            crate::estimators::net_variance(&z.iter().map(|p| p[0]).collect::<Vec<_>>())
        };
        let reps: Vec<f64> = (0..64)
            .map(|r| net_var(&sobol_scrambled_normal(1, 256, 3, r)))
            .collect();
        let s = crate::estimators::sample_stats(&reps);
        assert!(
            (s.mean - 1.0).abs() < 3.0 * s.std_error_mean,
            "{} +- {}",
            s.mean,
            s.std_error_mean
        );
    }
}
