//! The flange force F_T: a stiff spring with a dead band, odd in the lateral wheel
//! displacement (docs/model.md, with correction 1):
//!
//! ```text
//! F_T(x) = exp(-alpha/(x - x_f)) - beta - kappa x   for 0 <= x < b
//! F_T(x) = k0 (x - delta)                             for b <= x
//! F_T(x) = -F_T(-x)                                   for x < 0
//! ```
//!
//! With the printed constants F_T(0) = exp(alpha/x_f) - beta = 3.05e-10 N, not exactly
//! 0 (beta is printed to ten digits); the model is implemented as printed.

use super::params::BogieParams;

/// F_T(x) [N] and dF_T/dx [N/m] at lateral displacement x [m].
pub fn flange_force(x: f64, p: &BogieParams) -> (f64, f64) {
    flange_force_on(x.abs() >= p.b, x, p)
}

/// F_T(x) and dF_T/dx by the law of the flange contact (`contact`: the linear spring)
/// or of the dead band, whichever side of the clearance b the displacement x lies on:
/// the law of one piece extended past b, for an integrator that steps onto b
/// ([`continuation::VectorField::eval_on`]). The dead band's law is smooth up to its
/// pole at x_f, 0.032 mm beyond b.
pub fn flange_force_on(contact: bool, x: f64, p: &BogieParams) -> (f64, f64) {
    let ax = x.abs();
    if !contact && ax >= p.x_f {
        // Past its pole the dead band's law is no extension of anything (it falls back
        // to -beta - kappa |x|): NaN makes an integrator's step that reached it fail
        // its error test and be cut, instead of passing on a force of the wrong side.
        return (f64::NAN, f64::NAN);
    }
    let (f, df) = if !contact {
        let inv_d = 1.0 / (ax - p.x_f);
        let e = (-p.alpha * inv_d).exp();
        (
            e - p.beta - p.kappa * ax,
            e * p.alpha * inv_d * inv_d - p.kappa,
        )
    } else {
        (p.k0 * (ax - p.delta), p.k0)
    };
    if x >= 0.0 { (f, df) } else { (-f, df) }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// F_T(0) = 0 and F_T'(0) = 0 up to the printing precision of beta and kappa (ten
    /// significant digits: |F_T(0)| < 1e-9 N, |F_T'(0)| < 1e-8 N/m, against forces of
    /// 1e2..1e5 N in contact).
    #[test]
    fn vanishes_with_zero_slope_at_origin() {
        let p = BogieParams::default();
        let (f, df) = flange_force(0.0, &p);
        assert!(f.abs() < 1e-9, "F_T(0) = {f}");
        assert!(df.abs() < 1e-8, "F_T'(0) = {df}");
    }

    /// Continuity at b: value to 1e-6 relative (docs/model.md: 100.010 N on both sides), slope
    /// to 0.02 % (docs/model.md: equal to k0 within 0.014 %).
    #[test]
    fn continuous_at_clearance() {
        let p = BogieParams::default();
        let below = flange_force(p.b * (1.0 - 1e-12), &p);
        let above = flange_force(p.b, &p);
        assert!(
            (below.0 - above.0).abs() < 1e-6 * above.0,
            "{below:?} vs {above:?}"
        );
        assert!((above.0 - 100.010).abs() < 5e-4, "F_T(b) = {}", above.0);
        assert!(
            (below.1 - above.1).abs() < 2e-4 * p.k0,
            "slopes {} vs {}",
            below.1,
            above.1
        );
    }

    #[test]
    fn odd_and_monotone() {
        let p = BogieParams::default();
        let mut last = f64::NEG_INFINITY;
        for i in -200..=200 {
            let x = 1.2e-2 * i as f64 / 200.0;
            let (f, df) = flange_force(x, &p);
            if x != 0.0 {
                let (g, dg) = flange_force(-x, &p);
                assert_eq!(f, -g);
                assert_eq!(df, dg);
            }
            assert!(f >= last - 1e-9, "not monotone at {x}");
            last = f;
        }
    }
}
