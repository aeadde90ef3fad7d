//! The wide box of vehicles: seeded random bogies far from the paper's, each of nine
//! parameters (m, I, k4, k6, D2, muN, Gpiab, lambda, a) scaled by 4^u with u uniform in
//! [-1, 1]. The tests check every outcome on it and the batch benchmark times it.

use crate::model::BogieParams;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The parameters the wide box scales.
pub const WIDE_BOX_PARAMETERS: [&str; 9] =
    ["m", "I", "k4", "k6", "D2", "muN", "Gpiab", "lambda", "a"];

/// `count` bogies of the wide box drawn from `seed`, each with a label that names it and
/// the `--set` options that reproduce it on the command line.
pub fn random_bogies(seed: u64, count: usize) -> Vec<(String, BogieParams)> {
    let mut rng = Pcg64::seed_from_u64(seed);
    (0..count)
        .map(|i| {
            let mut p = BogieParams::default();
            let mut label = format!("bogie {i} (seed {seed}):");
            for n in WIDE_BOX_PARAMETERS {
                // A uniform double in [0, 1) from the top 53 bits.
                let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                let f = 4f64.powf(2.0 * u - 1.0);
                let v = p.get(n).expect("a wide-box name is a parameter") * f;
                p.set(n, v)
                    .expect("a positive multiple of a default is settable");
                label.push_str(&format!(" --set {n}={v:.6e}"));
            }
            (label, p)
        })
        .collect()
}
