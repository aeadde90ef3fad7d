//! Creep forces of one wheelset: the saturating Vermeulen-Johnson law (docs/model.md,
//! "Creep forces", with correction 2 resolved: the left-hand side is F_R / (mu N)).
//!
//! ```text
//! xi_R = sqrt((xi_x/phi)^2 + (xi_y/psi)^2),  u = (G pi a b / mu N) xi_R
//! F_R / (mu N) = u - u^2/3 + u^3/27  (u < 3),  1  (u >= 3)
//! Fx = (xi_x/phi) F_R / xi_R,  Fy = (xi_y/psi) F_R / xi_R
//! ```
//! F_R / xi_R is evaluated as G pi a b (1 - u/3 + u^2/27) below saturation, so that
//! xi_R = 0 is no 0/0.

use super::params::BogieParams;

/// The creep forces of one wheelset and their derivatives with respect to the creepages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CreepForce {
    /// Lateral creep force Fx [N].
    pub fx: f64,
    /// Longitudinal creep force Fy [N].
    pub fy: f64,
    /// (dFx/dxi_x, dFx/dxi_y) [N].
    pub dfx: [f64; 2],
    /// (dFy/dxi_x, dFy/dxi_y) [N].
    pub dfy: [f64; 2],
    /// The saturation measure u [-]; the law saturates at u = 3.
    pub u: f64,
}

/// The creep forces for creepages (xi_x, xi_y).
pub fn creep_force(xi_x: f64, xi_y: f64, p: &BogieParams) -> CreepForce {
    CreepLaw::new(p).force(xi_x, xi_y)
}

/// The creep law with the constants it divides by inverted once (the bogie's vector
/// field evaluates it twice per call, and divisions were much of that call's time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CreepLaw {
    inv_phi: f64,
    inv_psi: f64,
    g_pi_ab: f64,
    mu_n: f64,
    /// G pi a b / (mu N): u = c xi_R.
    c: f64,
}

impl CreepLaw {
    pub(crate) fn new(p: &BogieParams) -> Self {
        Self {
            inv_phi: 1.0 / p.phi,
            inv_psi: 1.0 / p.psi,
            g_pi_ab: p.g_pi_ab,
            mu_n: p.mu_n,
            c: p.g_pi_ab / p.mu_n,
        }
    }

    /// The creep forces for creepages (xi_x, xi_y).
    pub(crate) fn force(&self, xi_x: f64, xi_y: f64) -> CreepForce {
        let (sx, sy) = (xi_x * self.inv_phi, xi_y * self.inv_psi);
        // sqrt of the sum of squares rather than hypot: the creepages are far from
        // overflow and underflow (|s| < 1e150), and libm's hypot took a seventh of the
        // time of a whole `bifur critical` (perf).
        let s = (sx * sx + sy * sy).sqrt();
        let u = self.c * s;
        // g = F_R / xi_R and its derivative with respect to xi_R.
        let (g, dg) = if u < 3.0 {
            (
                self.g_pi_ab * (1.0 - u * (1.0 / 3.0) + u * u * (1.0 / 27.0)),
                self.g_pi_ab * self.c * (u * (2.0 / 27.0) - 1.0 / 3.0),
            )
        } else {
            let inv_s = 1.0 / s;
            (self.mu_n * inv_s, -self.mu_n * inv_s * inv_s)
        };
        // dxi_R/dxi_x = sx / (phi xi_R): the terms dg * s_i s_j / xi_R vanish as
        // xi_R -> 0 (|s_i s_j| <= xi_R^2), which is the limit the forces' C1 derivative
        // takes there.
        let (wx, wy) = if s > 0.0 {
            let k = dg / s;
            (k * sx, k * sy)
        } else {
            (0.0, 0.0)
        };
        CreepForce {
            fx: sx * g,
            fy: sy * g,
            dfx: [(g + wx * sx) * self.inv_phi, wx * sy * self.inv_psi],
            dfy: [wy * sx * self.inv_phi, (g + wy * sy) * self.inv_psi],
            u,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> BogieParams {
        BogieParams::default()
    }

    /// The resultant sqrt(Fx^2 + Fy^2) = F_R is mu N (u - u^2/3 + u^3/27):
    /// check the law through the resultant, including exactly at and beyond saturation.
    #[test]
    fn resultant_follows_the_law() {
        let p = p();
        let c = p.g_pi_ab / p.mu_n;
        for u in [1e-4, 0.5, 1.7, 2.999, 3.0, 4.5, 50.0] {
            let s = u / c;
            // creepages at an angle so both components are active
            let (xi_x, xi_y) = (0.6 * s * p.phi, 0.8 * s * p.psi);
            let f = creep_force(xi_x, xi_y, &p);
            let f_r = (f.fx.powi(2) + f.fy.powi(2)).sqrt();
            let expected = if u < 3.0 {
                p.mu_n * (u - u * u / 3.0 + u.powi(3) / 27.0)
            } else {
                p.mu_n
            };
            assert!(
                (f_r - expected).abs() < 1e-9 * expected,
                "u = {u}: {f_r} vs {expected}"
            );
            assert!((f.u - u).abs() < 1e-12 * u.max(1.0));
        }
    }

    /// The law is C2 at u = 3: value, slope and curvature of F_R(u)/(mu N) match from
    /// both sides (u - u^2/3 + u^3/27 has value 1, slope 0, curvature 0 at u = 3).
    #[test]
    fn law_is_c2_at_saturation() {
        let fr = |u: f64| {
            if u < 3.0 {
                u - u * u / 3.0 + u.powi(3) / 27.0
            } else {
                1.0
            }
        };
        let h = 1e-4;
        let (l0, l1, l2) = (fr(3.0 - 2.0 * h), fr(3.0 - h), fr(3.0 - 1e-15));
        assert!((l2 - 1.0).abs() < 1e-14);
        let slope = (l2 - l1) / h;
        let curv = (l2 - 2.0 * l1 + l0) / (h * h);
        assert!(slope.abs() < 1e-7, "slope from below {slope}");
        assert!(curv.abs() < 1e-3, "curvature from below {curv}");
        // the creep force derivative is continuous across saturation
        let p = p();
        let c = p.g_pi_ab / p.mu_n;
        let below = creep_force(0.999_999_9 * 3.0 / c * p.phi, 0.0, &p);
        let above = creep_force(1.000_000_1 * 3.0 / c * p.phi, 0.0, &p);
        assert!((below.fx - above.fx).abs() < 1e-6 * p.mu_n);
        assert!((below.dfx[0] - above.dfx[0]).abs() < 1e-4 * below.dfx[0].abs().max(1.0));
    }

    /// At zero creepage the forces are linear with slopes G pi a b / phi and / psi.
    #[test]
    fn zero_creepage_is_finite_and_linear() {
        let p = p();
        let f = creep_force(0.0, 0.0, &p);
        assert_eq!((f.fx, f.fy), (0.0, 0.0));
        assert!((f.dfx[0] - p.g_pi_ab / p.phi).abs() < 1e-6);
        assert!((f.dfy[1] - p.g_pi_ab / p.psi).abs() < 1e-6);
        assert_eq!((f.dfx[1], f.dfy[0]), (0.0, 0.0));
    }
}
