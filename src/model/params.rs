//! The parameters of the Cooperrider bogie (docs/model.md, "Parameters"), with their names as
//! docs/model.md spells them, units, validation and lookup by name for `--set` and TOML files.

use serde::{Deserialize, Serialize};
use std::fmt;

/// All parameters of the bogie model, SI units. Defaults are the printed values of the
/// paper (docs/model.md); field docs give the unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BogieParams {
    /// Bogie mass m [kg].
    pub m: f64,
    /// Yaw moment of inertia I [kg m^2].
    #[serde(rename = "I")]
    pub inertia: f64,
    /// Wheelbase factor h [-]: the wheelsets sit at +-h a from the centre.
    pub h: f64,
    /// Half track gauge a [m].
    pub a: f64,
    /// Lateral damping D2 [N s/m] (enters the equations as 2 D2).
    #[serde(rename = "D2")]
    pub d2: f64,
    /// Flange spring stiffness k0 [N/m].
    pub k0: f64,
    /// Lateral spring stiffness k4 [N/m] (enters the equations as 2 k4).
    pub k4: f64,
    /// Torsional (yaw) spring stiffness k6 [N m/rad].
    pub k6: f64,
    /// Wheel conicity lambda [-].
    pub lambda: f64,
    /// Wheel rolling radius r0 [m].
    pub r0: f64,
    /// Flange clearance b [m] where the linear flange spring starts.
    pub b: f64,
    /// Offset delta of the linear flange spring [m].
    pub delta: f64,
    /// Kalker creep coefficient phi [-] (longitudinal scaling).
    pub phi: f64,
    /// Kalker creep coefficient psi [-] (lateral scaling).
    pub psi: f64,
    /// Creep stiffness G pi a b [N].
    #[serde(rename = "Gpiab")]
    pub g_pi_ab: f64,
    /// Normal load times friction coefficient mu N [N].
    #[serde(rename = "muN")]
    pub mu_n: f64,
    /// Dead-band exponent alpha [m].
    pub alpha: f64,
    /// Dead-band constant beta [N].
    pub beta: f64,
    /// Dead-band slope kappa [N/m].
    pub kappa: f64,
    /// Dead-band pole x_f [m] (must exceed b).
    pub x_f: f64,
}

impl Default for BogieParams {
    fn default() -> Self {
        Self {
            m: 4963.0,
            inertia: 8135.0,
            h: 1.5,
            a: 0.7163,
            d2: 29200.0,
            k0: 14.60e6,
            k4: 0.1823e6,
            k6: 2.710e6,
            lambda: 0.05,
            r0: 0.4572,
            b: 0.910685e-2,
            delta: 0.0091,
            phi: 0.60252,
            psi: 0.54219,
            g_pi_ab: 6.563e6,
            mu_n: 1e4,
            alpha: 0.1474128791e-3,
            beta: 1.016261260,
            kappa: 1.793756792,
            x_f: 0.9138788366e-2,
        }
    }
}

/// What values a parameter may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Domain {
    /// Strictly positive (masses, lengths, creep constants).
    Positive,
    /// Zero or positive (suspension elements may be removed).
    NonNegative,
    /// Any finite value.
    Finite,
}

/// Name, unit and domain of every parameter, in docs/model.md's order.
const TABLE: [(&str, &str, Domain); 20] = [
    ("m", "kg", Domain::Positive),
    ("I", "kg m^2", Domain::Positive),
    ("h", "-", Domain::Positive),
    ("a", "m", Domain::Positive),
    ("D2", "N s/m", Domain::NonNegative),
    ("k0", "N/m", Domain::Positive),
    ("k4", "N/m", Domain::NonNegative),
    ("k6", "N m/rad", Domain::NonNegative),
    ("lambda", "-", Domain::Positive),
    ("r0", "m", Domain::Positive),
    ("b", "m", Domain::Positive),
    ("delta", "m", Domain::Finite),
    ("phi", "-", Domain::Positive),
    ("psi", "-", Domain::Positive),
    ("Gpiab", "N", Domain::Positive),
    ("muN", "N", Domain::Positive),
    ("alpha", "m", Domain::Positive),
    ("beta", "N", Domain::Finite),
    ("kappa", "N/m", Domain::Finite),
    ("x_f", "m", Domain::Positive),
];

/// What each parameter is, and how it is tied to others, for `bifur params`.
const MEANINGS: [(&str, &str); 20] = [
    ("m", "bogie mass"),
    ("I", "yaw moment of inertia of the bogie"),
    (
        "h",
        "wheelbase factor: the wheelsets sit at +-h a from the centre (h a = 1.07445 m)",
    ),
    ("a", "half track gauge"),
    (
        "D2",
        "lateral damper to the car body (enters the equations as 2 D2)",
    ),
    (
        "k0",
        "stiffness of the linear flange spring beyond the clearance b",
    ),
    (
        "k4",
        "lateral spring to the car body (enters the equations as 2 k4)",
    ),
    ("k6", "yaw (torsional) spring to the car body"),
    ("lambda", "wheel conicity"),
    ("r0", "wheel rolling radius"),
    (
        "b",
        "flange clearance where the linear flange spring starts; must lie below x_f; not derived (F_T jumps at b unless the dead band meets k0 (b - delta))",
    ),
    ("delta", "offset of the linear flange spring k0 (x - delta)"),
    (
        "phi",
        "Kalker coefficient scaling the longitudinal creepage",
    ),
    ("psi", "Kalker coefficient scaling the lateral creepage"),
    (
        "Gpiab",
        "creep stiffness G pi a b (shear modulus times contact-ellipse area)",
    ),
    (
        "muN",
        "friction coefficient times normal load: the saturated creep force",
    ),
    (
        "alpha",
        "dead-band exponent of exp(-alpha/(x - x_f)); setting it re-derives beta and kappa",
    ),
    (
        "beta",
        "dead-band constant; derived: beta = exp(alpha/x_f) (F_T(0) = 0)",
    ),
    (
        "kappa",
        "dead-band slope; derived: kappa = beta alpha/x_f^2 (F_T'(0) = 0)",
    ),
    (
        "x_f",
        "dead-band pole; must exceed b; setting it re-derives beta and kappa",
    ),
];

/// How closely beta and kappa must satisfy their relations to alpha and x_f.
pub const DEAD_BAND_TOL: f64 = 1e-6;

/// A parameter name or value that cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamError {
    /// No parameter has this name.
    UnknownName(String),
    /// The value is outside the parameter's domain.
    BadValue {
        name: String,
        value: f64,
        requirement: &'static str,
    },
    /// The parameters are individually valid but inconsistent together.
    Inconsistent(String),
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::UnknownName(n) => write!(
                f,
                "unknown parameter '{n}' (valid names: {})",
                BogieParams::names().join(", ")
            ),
            ParamError::BadValue {
                name,
                value,
                requirement,
            } => {
                write!(
                    f,
                    "parameter {name} = {value} is invalid: it must be {requirement}"
                )
            }
            ParamError::Inconsistent(msg) => write!(f, "inconsistent parameters: {msg}"),
        }
    }
}

impl std::error::Error for ParamError {}

impl BogieParams {
    /// The parameter names as docs/model.md spells them.
    pub fn names() -> Vec<&'static str> {
        TABLE.iter().map(|(n, _, _)| *n).collect()
    }

    /// What a parameter is (and what it is tied to), by name.
    pub fn meaning(name: &str) -> Option<&'static str> {
        MEANINGS.iter().find(|(n, _)| *n == name).map(|(_, m)| *m)
    }

    /// The smallest value a parameter may take (0 for masses, lengths, stiffnesses,
    /// dampers and creep constants; None for the offsets that may have either sign).
    pub fn lower_bound(name: &str) -> Option<f64> {
        TABLE
            .iter()
            .find(|(n, _, _)| *n == name)
            .and_then(|(_, _, d)| match d {
                Domain::Positive | Domain::NonNegative => Some(0.0),
                Domain::Finite => None,
            })
    }

    /// Whether a parameter is derived from others (beta, kappa).
    pub fn is_derived(name: &str) -> bool {
        matches!(name, "beta" | "kappa")
    }

    /// The unit of a parameter, by name.
    pub fn unit(name: &str) -> Option<&'static str> {
        TABLE
            .iter()
            .find(|(n, _, _)| *n == name)
            .map(|(_, u, _)| *u)
    }

    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "m" => &mut self.m,
            "I" => &mut self.inertia,
            "h" => &mut self.h,
            "a" => &mut self.a,
            "D2" => &mut self.d2,
            "k0" => &mut self.k0,
            "k4" => &mut self.k4,
            "k6" => &mut self.k6,
            "lambda" => &mut self.lambda,
            "r0" => &mut self.r0,
            "b" => &mut self.b,
            "delta" => &mut self.delta,
            "phi" => &mut self.phi,
            "psi" => &mut self.psi,
            "Gpiab" => &mut self.g_pi_ab,
            "muN" => &mut self.mu_n,
            "alpha" => &mut self.alpha,
            "beta" => &mut self.beta,
            "kappa" => &mut self.kappa,
            "x_f" => &mut self.x_f,
            _ => return None,
        })
    }

    /// The value of a parameter, by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.clone().slot(name).map(|v| *v)
    }

    /// Sets a parameter by name, checking its domain (not the consistency of the whole
    /// set: call [`BogieParams::validate`] after the last change).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let (_, _, domain) = TABLE
            .iter()
            .find(|(n, _, _)| *n == name)
            .ok_or_else(|| ParamError::UnknownName(name.to_string()))?;
        check_domain(name, value, *domain)?;
        let slot = self
            .slot(name)
            .ok_or_else(|| ParamError::UnknownName(name.to_string()))?;
        let old = *slot;
        *slot = value;
        if name == "alpha" || name == "x_f" {
            let beta = (self.alpha / self.x_f).exp();
            if !(beta.is_finite() && (beta * self.alpha / (self.x_f * self.x_f)).is_finite()) {
                let _ = self.slot(name).map(|s| *s = old);
                return Err(ParamError::Inconsistent(format!(
                    "{name} = {value} makes the derived dead-band constants beta = exp(alpha/x_f) and kappa = beta alpha/x_f^2 overflow (alpha/x_f = {:e})",
                    if name == "alpha" {
                        value / self.x_f
                    } else {
                        self.alpha / value
                    }
                )));
            }
            self.derive_dead_band();
        }
        Ok(())
    }

    /// Recomputes the dead-band constants from alpha and x_f so that F_T(0) = 0 and
    /// F_T'(0) = 0: beta = exp(alpha / x_f), kappa = beta alpha / x_f^2. Setting alpha or
    /// x_f calls this; the printed beta and kappa satisfy both relations to 3e-10.
    pub fn derive_dead_band(&mut self) {
        self.beta = (self.alpha / self.x_f).exp();
        self.kappa = self.beta * self.alpha / (self.x_f * self.x_f);
    }

    /// Checks every parameter's domain and their joint consistency.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, _, domain) in TABLE {
            let value = self
                .get(name)
                .ok_or_else(|| ParamError::UnknownName(name.to_string()))?;
            check_domain(name, value, domain)?;
        }
        let beta = (self.alpha / self.x_f).exp();
        let kappa = beta * self.alpha / (self.x_f * self.x_f);
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(f64::MIN_POSITIVE);
        if !beta.is_finite()
            || rel(self.beta, beta) > DEAD_BAND_TOL
            || rel(self.kappa, kappa) > DEAD_BAND_TOL
        {
            return Err(ParamError::Inconsistent(format!(
                "beta = {} and kappa = {} must equal exp(alpha/x_f) = {beta} and exp(alpha/x_f) alpha/x_f^2 = {kappa} \
                 (to {DEAD_BAND_TOL:e} relative; that makes F_T(0) = 0 and F_T'(0) = 0): set alpha and x_f and \
                 bifur derives beta and kappa",
                self.beta, self.kappa
            )));
        }
        if self.b >= self.x_f {
            return Err(ParamError::Inconsistent(format!(
                "the flange clearance b = {} must lie below the dead-band pole x_f = {} \
                 (the dead-band law exp(-alpha/(x - x_f)) is defined for x < x_f)",
                self.b, self.x_f
            )));
        }
        Ok(())
    }
}

fn check_domain(name: &str, value: f64, domain: Domain) -> Result<(), ParamError> {
    let (ok, requirement) = match domain {
        Domain::Positive => (value.is_finite() && value > 0.0, "finite and positive"),
        Domain::NonNegative => (value.is_finite() && value >= 0.0, "finite and non-negative"),
        Domain::Finite => (value.is_finite(), "finite"),
    };
    if ok {
        Ok(())
    } else {
        Err(ParamError::BadValue {
            name: name.to_string(),
            value,
            requirement,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_round_trips() {
        // Setting one name changes exactly the serde field of that name, and for alpha
        // and x_f also the derived beta and kappa.
        let base = serde_json::to_value(BogieParams::default()).unwrap();
        for name in BogieParams::names() {
            let derived =
                |key: &str| (name == "alpha" || name == "x_f") && (key == "beta" || key == "kappa");
            let mut p = BogieParams::default();
            let v = p.get(name).unwrap() * 1.001;
            p.set(name, v).unwrap();
            assert_eq!(p.get(name), Some(v), "{name}");
            let changed = serde_json::to_value(&p).unwrap();
            for (key, value) in base.as_object().unwrap() {
                assert_eq!(
                    changed[key] != *value,
                    key == name || derived(key),
                    "{name} vs field {key}"
                );
            }
            assert!(BogieParams::unit(name).is_some());
        }
        BogieParams::default().validate().unwrap();
    }

    /// Setting x_f (or alpha) re-derives beta and kappa, so F_T(0) = 0 and F_T'(0) = 0
    /// still hold; a beta or kappa that breaks them is rejected, naming the relation.
    #[test]
    fn dead_band_constants_follow_alpha_and_x_f() {
        let mut p = BogieParams::default();
        p.set("x_f", 0.0095).unwrap();
        assert!((p.beta - (p.alpha / 0.0095).exp()).abs() < 1e-15);
        assert!((p.kappa - p.beta * p.alpha / (0.0095 * 0.0095)).abs() < 1e-12);
        p.validate().unwrap();
        let mut q = BogieParams::default();
        q.set("beta", 1.1).unwrap();
        let e = q.validate().unwrap_err().to_string();
        assert!(
            e.contains("exp(alpha/x_f)") && e.contains("beta = 1.1"),
            "{e}"
        );
    }

    #[test]
    fn set_changes_the_named_field_only() {
        let mut p = BogieParams::default();
        p.set("k4", 2.0e5).unwrap();
        assert_eq!(p.k4, 2.0e5);
        p.set("I", 9000.0).unwrap();
        assert_eq!(p.inertia, 9000.0);
        let q = BogieParams {
            k4: 2.0e5,
            inertia: 9000.0,
            ..Default::default()
        };
        assert_eq!(p, q);
    }

    #[test]
    fn rejects_bad_names_and_values() {
        let mut p = BogieParams::default();
        let e = p.set("k7", 1.0).unwrap_err().to_string();
        assert!(
            e.contains("k7") && e.contains("k4") && e.contains("D2"),
            "{e}"
        );
        assert!(p.set("m", -1.0).unwrap_err().to_string().contains("m = -1"));
        assert!(p.set("m", f64::NAN).is_err());
        assert!(p.set("k6", f64::INFINITY).is_err());
        assert!(p.set("k4", 0.0).is_ok());
        p.set("b", 0.02).unwrap();
        assert!(matches!(p.validate(), Err(ParamError::Inconsistent(_))));
    }

    /// Serde names are docs/model.md's names, so JSON output and TOML input agree with `--set`.
    #[test]
    fn serde_uses_model_names() {
        let json = serde_json::to_value(BogieParams::default()).unwrap();
        let obj = json.as_object().unwrap();
        let mut keys: Vec<&str> = obj.keys().map(|s| s.as_str()).collect();
        keys.sort();
        let mut names = BogieParams::names();
        names.sort();
        assert_eq!(keys, names);
    }
}
