//! The random inputs: model parameters with distributions (normal, truncated normal,
//! lognormal, uniform, beta) and optional correlations, as they enter the equations
//! (docs/model.md, "The stochastic model", and correction 3 on k4 and D2).
//!
//! Every input is a function of one standard normal germ, x_i = F_i^{-1}(Phi(y_i))
//! (`uq::distributions`, which says why a transform rather than an Askey family per
//! input). Correlations are those of the germs y = L z, L the Cholesky factor of their
//! correlation matrix (a Gaussian copula): for normal inputs the Pearson correlation of
//! the parameters, for lognormal ones that of their logarithms. The studies work in the
//! independent standard normals z.
//!
//! A parameter that cannot be negative (a stiffness, a mass) must get a distribution
//! that cannot either: a normal input is refused when it is negative with a probability
//! above 1e-9 (the mean within 6 standard deviations of 0); bounded ones need lower >= 0.

use crate::model::{BogieParams, ParamError};
use serde::{Deserialize, Serialize};
pub use uq::distributions::Distribution;
use uq::distributions::{DistributionError, cholesky};

/// Why a set of random inputs is refused, with the values that say so.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputsError {
    /// No uncertain parameter at all.
    #[error("no uncertain parameters")]
    Empty,
    /// A name that is no model parameter.
    #[error("unknown parameter '{name}' (valid names: {})", BogieParams::names().join(", "))]
    UnknownParameter { name: String },
    /// A preset was asked for a parameter it has no distribution of.
    #[error(
        "no built-in distribution for '{name}' (built-in: {}; use --inputs FILE.toml for others)",
        PRESET_NAMES.join(", ")
    )]
    NoPreset { name: String },
    /// The relative standard deviation of `RandomInputs::relative`.
    #[error("the relative standard deviation {0} must be finite and positive")]
    RelativeStd(f64),
    /// A derived parameter (beta, kappa).
    #[error("'{name}' is derived from alpha and x_f and cannot be uncertain by itself")]
    Derived { name: String },
    /// A parameter listed twice.
    #[error("parameter '{name}' is listed twice")]
    Twice { name: String },
    /// An invalid distribution.
    #[error("{name} ({family}): {source}")]
    Distribution {
        name: String,
        family: &'static str,
        source: DistributionError,
    },
    /// A normal input of a parameter that cannot be negative, too often negative.
    #[error(
        "{name}: a normal with mean {mean} and std {std} is negative with probability {probability:.1e}; a parameter that cannot be negative needs lognormal, truncated-normal (lower >= 0), uniform or beta"
    )]
    NegativeNormal {
        name: String,
        mean: f64,
        std: f64,
        probability: f64,
    },
    /// A bounded input of a parameter that cannot be negative reaching below 0.
    #[error(
        "{name}: the {family} reaches {lower}, but the parameter cannot be negative (lower >= 0 needed)"
    )]
    NegativeSupport {
        name: String,
        family: &'static str,
        lower: f64,
    },
    /// A correlation of a parameter that is not an input.
    #[error("correlation names '{name}', which is not an uncertain input")]
    CorrelationOfNoInput { name: String },
    /// A correlation of an input with itself.
    #[error("correlation of '{name}' with itself")]
    SelfCorrelation { name: String },
    /// A correlation outside (-1, 1).
    #[error("correlation of {a} and {b} = {rho} must lie strictly between -1 and 1")]
    CorrelationRange { a: String, b: String, rho: f64 },
    /// A pair correlated twice.
    #[error("correlation of {a} and {b} is given twice")]
    CorrelationTwice { a: String, b: String },
    /// Correlations that are no correlation matrix.
    #[error(
        "the correlations are not a valid correlation matrix (not positive definite at '{at}')"
    )]
    NotPositiveDefinite { at: String },
    /// A file that is no TOML.
    #[error("malformed TOML: {0}")]
    Toml(String),
    /// A top-level entry that is not a table.
    #[error("'{name}' must be a table with its distribution")]
    NotATable { name: String },
    /// A correlation key that names no pair.
    #[error("correlation key '{key}' must name two parameters: \"k4,D2\"")]
    CorrelationKey { key: String },
    /// A value that must be a number.
    #[error("{owner}.{key} must be a number, found {found}")]
    NotANumber {
        owner: String,
        key: String,
        found: &'static str,
    },
    /// `distribution = ...` that is not a string.
    #[error("{name}.distribution must be a string, found {found}")]
    FamilyNotAString { name: String, found: &'static str },
    /// An unknown distribution family.
    #[error(
        "{name}: unknown distribution '{family}' (normal, truncated-normal, lognormal, uniform, beta)"
    )]
    UnknownFamily { name: String, family: String },
    /// A key the family does not take.
    #[error("{name}: unknown key '{key}' for a {family} distribution (expected {expected})")]
    UnknownKey {
        name: String,
        key: String,
        family: String,
        expected: String,
    },
    /// A key the family needs.
    #[error("{name} lacks '{key}'")]
    Lacks { name: String, key: &'static str },
    /// Both std and variance.
    #[error("{name}: give std or variance, not both")]
    StdAndVariance { name: String },
    /// A variance that is not positive.
    #[error("variance of {name} = {value} must be finite and positive")]
    Variance { name: String, value: f64 },
    /// Neither std nor variance.
    #[error("{name} lacks 'std' (or 'variance')")]
    LacksStd { name: String },
    /// The parameters at a point of the inputs' space are not a valid bogie.
    #[error("at z = {z:?}: {source}")]
    Params { z: Vec<f64>, source: ParamError },
}

/// One uncertain parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertainInput {
    /// Model parameter name (as in docs/model.md).
    pub name: String,
    /// Its distribution.
    #[serde(flatten)]
    pub distribution: Distribution,
}

/// A correlation between the germs of two inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Correlation {
    /// The first parameter.
    pub a: String,
    /// The second parameter.
    pub b: String,
    /// The correlation coefficient of their standard normal germs, in (-1, 1).
    pub rho: f64,
}

/// How the paper's per-side k4 and D2 enter the equations (docs/model.md, correction 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Preset {
    /// The equation's k4 (D2) is the sum of two independent per-side springs (dampers),
    /// each with the printed distribution: mean 2 x, variance 2 x the printed ones.
    IndependentSides,
    /// The equation's k4 (D2) is twice one per-side spring (damper), fully correlated
    /// sides: mean 2 x, variance 4 x the printed ones.
    CorrelatedSides,
}

/// The uncertain parameters of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RandomInputs {
    /// The inputs.
    pub inputs: Vec<UncertainInput>,
    /// Correlations of their germs (none: independent).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub correlations: Vec<Correlation>,
}

/// The names that may be uncertain in the built-in presets.
pub const PRESET_NAMES: [&str; 3] = ["k6", "k4", "D2"];

/// The nine parameters of the many-parameter sensitivity study.
pub const SENSITIVITY_NAMES: [&str; 9] =
    ["m", "I", "k4", "k6", "D2", "muN", "Gpiab", "lambda", "a"];

/// The largest probability of a negative value accepted from a normal input of a
/// parameter that cannot be negative.
pub const NEGATIVE_PROBABILITY_TOL: f64 = 1e-9;

impl RandomInputs {
    /// The built-in normal distributions for the given parameter names (a subset of
    /// k6, k4, D2).
    pub fn preset(names: &[&str], preset: Preset) -> Result<Self, InputsError> {
        let side_factor = match preset {
            Preset::IndependentSides => 2.0,
            Preset::CorrelatedSides => 4.0,
        };
        let mut inputs = Vec::new();
        for &name in names {
            let (mean, variance): (f64, f64) = match name {
                // printed as is: k6 ~ N(2.71e6, 1.84e10)
                "k6" => (2.71e6, 1.84e10),
                // per side N(9.12e4, 4.15e7)
                "k4" => (2.0 * 9.12e4, side_factor * 4.15e7),
                // per side N(1.46e4, 1.07e6)
                "D2" => (2.0 * 1.46e4, side_factor * 1.07e6),
                other => return Err(InputsError::NoPreset { name: other.into() }),
            };
            inputs.push(UncertainInput {
                name: name.to_string(),
                distribution: Distribution::Normal {
                    mean,
                    std: variance.sqrt(),
                },
            });
        }
        Self::new(inputs, Vec::new())
    }

    /// Lognormal inputs around the parameters' values in `base`, each with the standard
    /// deviation `relative_std` times its value: the default of the sensitivity study
    /// (lognormal because every one of them is positive).
    pub fn relative(
        names: &[&str],
        base: &BogieParams,
        relative_std: f64,
    ) -> Result<Self, InputsError> {
        if !(relative_std.is_finite() && relative_std > 0.0) {
            return Err(InputsError::RelativeStd(relative_std));
        }
        let inputs = names
            .iter()
            .map(|&name| {
                let mean = base
                    .get(name)
                    .ok_or_else(|| InputsError::UnknownParameter { name: name.into() })?;
                Ok(UncertainInput {
                    name: name.to_string(),
                    distribution: Distribution::LogNormal {
                        mean,
                        std: relative_std * mean.abs(),
                    },
                })
            })
            .collect::<Result<Vec<_>, InputsError>>()?;
        Self::new(inputs, Vec::new())
    }

    /// Checked inputs: known, non-derived parameter names, each once; valid
    /// distributions that respect the parameter's sign; correlations between listed
    /// inputs, each pair once, in (-1, 1), forming a positive definite matrix.
    pub fn new(
        inputs: Vec<UncertainInput>,
        correlations: Vec<Correlation>,
    ) -> Result<Self, InputsError> {
        if inputs.is_empty() {
            return Err(InputsError::Empty);
        }
        let valid = BogieParams::names();
        for (i, g) in inputs.iter().enumerate() {
            let name = || g.name.clone();
            if !valid.contains(&g.name.as_str()) {
                return Err(InputsError::UnknownParameter { name: name() });
            }
            if BogieParams::is_derived(&g.name) {
                return Err(InputsError::Derived { name: name() });
            }
            if inputs[..i].iter().any(|h| h.name == g.name) {
                return Err(InputsError::Twice { name: name() });
            }
            g.distribution
                .validate()
                .map_err(|source| InputsError::Distribution {
                    name: name(),
                    family: g.distribution.family(),
                    source,
                })?;
            check_sign(g)?;
        }
        let out = Self {
            inputs,
            correlations,
        };
        out.correlation_factor()?;
        Ok(out)
    }

    /// The lower Cholesky factor of the germs' correlation matrix (None: independent).
    fn correlation_factor(&self) -> Result<Option<Vec<Vec<f64>>>, InputsError> {
        if self.correlations.is_empty() {
            return Ok(None);
        }
        let d = self.dim();
        let mut r = vec![vec![0.0; d]; d];
        for (i, row) in r.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        let index = |n: &str| {
            self.inputs
                .iter()
                .position(|g| g.name == n)
                .ok_or_else(|| InputsError::CorrelationOfNoInput { name: n.into() })
        };
        for c in &self.correlations {
            let (i, j) = (index(&c.a)?, index(&c.b)?);
            if i == j {
                return Err(InputsError::SelfCorrelation { name: c.a.clone() });
            }
            if !(c.rho.is_finite() && c.rho.abs() < 1.0) {
                return Err(InputsError::CorrelationRange {
                    a: c.a.clone(),
                    b: c.b.clone(),
                    rho: c.rho,
                });
            }
            if r[i][j] != 0.0 {
                return Err(InputsError::CorrelationTwice {
                    a: c.a.clone(),
                    b: c.b.clone(),
                });
            }
            r[i][j] = c.rho;
            r[j][i] = c.rho;
        }
        cholesky(&r)
            .map(Some)
            .map_err(|k| InputsError::NotPositiveDefinite {
                at: self.inputs[k].name.clone(),
            })
    }

    /// Reads inputs from TOML: one table per parameter with its distribution
    /// (`distribution` = "normal" (the default), "truncated-normal", "lognormal",
    /// "uniform" or "beta", and its parameters: `mean` and `std` or `variance`; `lower`
    /// and `upper`; `alpha` and `beta`), and an optional table `[correlation]` of
    /// `"name1,name2" = rho`.
    pub fn from_toml(text: &str) -> Result<Self, InputsError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| InputsError::Toml(e.message().into()))?;
        let mut inputs = Vec::new();
        let mut correlations = Vec::new();
        for (name, value) in &table {
            let t = value
                .as_table()
                .ok_or_else(|| InputsError::NotATable { name: name.clone() })?;
            if name == "correlation" {
                for (pair, rho) in t {
                    let (a, b) = pair
                        .split_once(',')
                        .ok_or_else(|| InputsError::CorrelationKey { key: pair.clone() })?;
                    correlations.push(Correlation {
                        a: a.trim().to_string(),
                        b: b.trim().to_string(),
                        rho: number(pair, "correlation", rho)?,
                    });
                }
                continue;
            }
            inputs.push(UncertainInput {
                name: name.clone(),
                distribution: distribution_from_toml(name, t)?,
            });
        }
        Self::new(inputs, correlations)
    }

    /// Number of inputs d.
    pub fn dim(&self) -> usize {
        self.inputs.len()
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<String> {
        self.inputs.iter().map(|g| g.name.clone()).collect()
    }

    /// The names of the inputs with bounded distributions (uniform, beta, truncated
    /// normal), whose Hermite chaos converges slowly in the order (`uq::distributions`).
    pub fn bounded(&self) -> Vec<String> {
        self.inputs
            .iter()
            .filter(|g| {
                let (lo, hi) = g.distribution.support();
                lo.is_finite() && hi.is_finite()
            })
            .map(|g| g.name.clone())
            .collect()
    }

    /// Independent normal inputs as (mean, std) (None if any is not normal or any are
    /// correlated): what the Galerkin system needs.
    pub fn independent_normals(&self) -> Option<Vec<(f64, f64)>> {
        if !self.correlations.is_empty() {
            return None;
        }
        self.inputs
            .iter()
            .map(|g| match g.distribution {
                Distribution::Normal { mean, std } => Some((mean, std)),
                _ => None,
            })
            .collect()
    }

    /// The parameter values at the independent standard normal point z.
    pub fn values_at(&self, z: &[f64]) -> Vec<f64> {
        let y: Vec<f64> = match self.correlation_factor() {
            Ok(Some(l)) => l
                .iter()
                .map(|row| row.iter().zip(z).map(|(a, b)| a * b).sum())
                .collect(),
            _ => z.to_vec(),
        };
        self.inputs
            .iter()
            .zip(y)
            .map(|(g, y)| g.distribution.from_standard_normal(y))
            .collect()
    }

    /// The parameter values at z by name.
    pub fn named_values_at(&self, z: &[f64]) -> std::collections::BTreeMap<String, f64> {
        self.names().into_iter().zip(self.values_at(z)).collect()
    }

    /// The model parameters for the standard normal vector z.
    pub fn params_at(&self, base: &BogieParams, z: &[f64]) -> Result<BogieParams, InputsError> {
        let at = |source| InputsError::Params {
            z: z.to_vec(),
            source,
        };
        let mut p = base.clone();
        for (g, x) in self.inputs.iter().zip(self.values_at(z)) {
            p.set(&g.name, x).map_err(at)?;
        }
        p.validate().map_err(at)?;
        Ok(p)
    }
}

/// Refuses a distribution that reaches below the parameter's lower bound (0 for all but
/// the offsets).
fn check_sign(g: &UncertainInput) -> Result<(), InputsError> {
    let Some(floor) = BogieParams::lower_bound(&g.name) else {
        return Ok(());
    };
    let d = &g.distribution;
    match *d {
        Distribution::Normal { mean, std } => {
            let p = d.cdf(floor);
            if p > NEGATIVE_PROBABILITY_TOL {
                return Err(InputsError::NegativeNormal {
                    name: g.name.clone(),
                    mean,
                    std,
                    probability: p,
                });
            }
        }
        _ => {
            let (lower, _) = d.support();
            if lower < floor {
                return Err(InputsError::NegativeSupport {
                    name: g.name.clone(),
                    family: d.family(),
                    lower,
                });
            }
        }
    }
    Ok(())
}

fn number(key: &str, owner: &str, v: &toml::Value) -> Result<f64, InputsError> {
    match v {
        toml::Value::Float(f) => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        other => Err(InputsError::NotANumber {
            owner: owner.into(),
            key: key.into(),
            found: other.type_str(),
        }),
    }
}

fn distribution_from_toml(name: &str, t: &toml::Table) -> Result<Distribution, InputsError> {
    let family = match t.get("distribution") {
        None => "normal",
        Some(toml::Value::String(s)) => s.as_str(),
        Some(other) => {
            return Err(InputsError::FamilyNotAString {
                name: name.into(),
                found: other.type_str(),
            });
        }
    };
    let allowed: &[&str] = match family {
        "normal" | "lognormal" => &["mean", "std", "variance"],
        "truncated-normal" => &["mean", "std", "variance", "lower", "upper"],
        "uniform" => &["lower", "upper"],
        "beta" => &["alpha", "beta", "lower", "upper"],
        other => {
            return Err(InputsError::UnknownFamily {
                name: name.into(),
                family: other.into(),
            });
        }
    };
    if let Some(extra) = t
        .keys()
        .find(|k| *k != "distribution" && !allowed.contains(&k.as_str()))
    {
        return Err(InputsError::UnknownKey {
            name: name.into(),
            key: extra.clone(),
            family: family.into(),
            expected: allowed.join(", "),
        });
    }
    let get = |key: &str| t.get(key).map(|v| number(key, name, v)).transpose();
    let need = |key: &'static str| {
        get(key)?.ok_or_else(|| InputsError::Lacks {
            name: name.into(),
            key,
        })
    };
    let std = || -> Result<f64, InputsError> {
        match (get("std")?, get("variance")?) {
            (Some(_), Some(_)) => Err(InputsError::StdAndVariance { name: name.into() }),
            (Some(s), None) => Ok(s),
            (None, Some(v)) if v > 0.0 => Ok(v.sqrt()),
            (None, Some(v)) => Err(InputsError::Variance {
                name: name.into(),
                value: v,
            }),
            (None, None) => Err(InputsError::LacksStd { name: name.into() }),
        }
    };
    Ok(match family {
        "normal" => Distribution::Normal {
            mean: need("mean")?,
            std: std()?,
        },
        "lognormal" => Distribution::LogNormal {
            mean: need("mean")?,
            std: std()?,
        },
        "truncated-normal" => Distribution::TruncatedNormal {
            mean: need("mean")?,
            std: std()?,
            lower: get("lower")?.unwrap_or(f64::NEG_INFINITY),
            upper: get("upper")?.unwrap_or(f64::INFINITY),
        },
        "uniform" => Distribution::Uniform {
            lower: need("lower")?,
            upper: need("upper")?,
        },
        _ => Distribution::Beta {
            alpha: need("alpha")?,
            beta: need("beta")?,
            lower: need("lower")?,
            upper: need("upper")?,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn normal(inputs: &RandomInputs, i: usize) -> (f64, f64) {
        match inputs.inputs[i].distribution {
            Distribution::Normal { mean, std } => (mean, std),
            _ => panic!("not normal"),
        }
    }

    #[test]
    fn presets_follow_model_card() {
        let r = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
        assert_eq!(normal(&r, 1).0, 1.824e5);
        assert!((normal(&r, 1).1.powi(2) - 8.30e7).abs() < 1e-6);
        assert!((normal(&r, 2).1.powi(2) - 2.14e6).abs() < 1e-6);
        assert!((normal(&r, 1).1 / normal(&r, 1).0 - 0.05).abs() < 0.001);
        let c = RandomInputs::preset(&["k4"], Preset::CorrelatedSides).unwrap();
        assert!((normal(&c, 0).1.powi(2) - 1.66e8).abs() < 1e-6);
        assert_eq!(
            RandomInputs::preset(&["m"], Preset::IndependentSides),
            Err(InputsError::NoPreset { name: "m".into() })
        );
    }

    #[test]
    fn toml_inputs_and_errors() {
        let r = RandomInputs::from_toml(
            "[k6]\nmean = 2.7e6\nvariance = 1e10\n[m]\nmean = 5000\nvariance = 100\n",
        )
        .unwrap();
        assert_eq!(r.names(), vec!["k6", "m"]);
        let p = r.params_at(&BogieParams::default(), &[1.0, -2.0]).unwrap();
        assert_eq!(p.k6, 2.7e6 + 1e5);
        assert_eq!(p.m, 4980.0);
        let err = |t: &str| RandomInputs::from_toml(t).unwrap_err();
        use InputsError as E;
        assert!(matches!(
            err("[k6]\nmean = 1\nvariance = 0\n"),
            E::Variance { value: 0.0, .. }
        ));
        assert!(matches!(
            err("[k6]\nmean = 1e6\nstd = -1\n"),
            E::Distribution {
                family: "normal",
                ..
            }
        ));
        assert!(
            matches!(err("[k7]\nmean = 1\nvariance = 1\n"), E::UnknownParameter { name } if name == "k7")
        );
        assert!(matches!(err("[k6]\nmean = 1\n"), E::LacksStd { .. }));
        assert!(matches!(err("k6 = 3"), E::NotATable { name } if name == "k6"));
        assert!(matches!(
            err("[k6]\ndistribution = \"uniform\"\nlower = 3e6\nupper = 2e6\n"),
            E::Distribution {
                family: "uniform",
                ..
            }
        ));
        assert!(matches!(
            err("[k6]\ndistribution = \"gamma\"\nmean = 1\n"),
            E::UnknownFamily { family, .. } if family == "gamma"
        ));
        assert!(matches!(
            err("[k6]\ndistribution = \"uniform\"\nmean = 1\n"),
            E::UnknownKey { key, .. } if key == "mean"
        ));
        assert!(matches!(
            err("[beta]\nmean = 1\nstd = 0.01\n"),
            E::Derived { .. }
        ));
        // a stiffness that could go negative
        assert!(matches!(
            err("[k4]\nmean = 1.8e5\nstd = 1e5\n"),
            E::NegativeNormal { .. }
        ));
        assert!(matches!(
            err("[k4]\ndistribution = \"uniform\"\nlower = -1\nupper = 2e5\n"),
            E::NegativeSupport { lower: -1.0, .. }
        ));
        // the same spread as a lognormal is fine and stays positive
        let r = RandomInputs::from_toml(
            "[k4]\ndistribution = \"lognormal\"\nmean = 1.8e5\nstd = 1e5\n",
        )
        .unwrap();
        assert!(r.values_at(&[-9.0])[0] > 0.0);
    }

    /// Correlated germs: the parameters' correlation through quadrature equals rho for
    /// normal inputs; bad matrices are refused.
    #[test]
    fn correlations_are_those_of_the_germs() {
        let r = RandomInputs::from_toml(
            "[k4]\nmean = 1.8e5\nstd = 9e3\n[D2]\nmean = 2.9e4\nstd = 1.4e3\n[correlation]\n\"k4,D2\" = 0.6\n",
        )
        .unwrap();
        // order: D2, k4 (the TOML table is sorted)
        let rule = uq::cubature::tensor_rule(2, 4);
        let vals: Vec<Vec<f64>> = rule.nodes.iter().map(|z| r.values_at(z)).collect();
        let e = |f: &dyn Fn(&[f64]) -> f64| -> f64 {
            vals.iter().zip(&rule.weights).map(|(v, w)| w * f(v)).sum()
        };
        let (m0, m1) = (e(&|v| v[0]), e(&|v| v[1]));
        let cov = e(&|v| (v[0] - m0) * (v[1] - m1));
        let (s0, s1) = (
            e(&|v| (v[0] - m0).powi(2)).sqrt(),
            e(&|v| (v[1] - m1).powi(2)).sqrt(),
        );
        assert!((cov / (s0 * s1) - 0.6).abs() < 1e-12);
        let bad = |c: &str| {
            RandomInputs::from_toml(&format!(
                "[k4]\nmean = 1.8e5\nstd = 9e3\n[D2]\nmean = 2.9e4\nstd = 1.4e3\n[k6]\nmean = 2.7e6\nstd = 1e5\n[correlation]\n{c}"
            ))
            .unwrap_err()
        };
        assert!(matches!(
            bad("\"k4,D2\" = 1.0\n"),
            InputsError::CorrelationRange { rho: 1.0, .. }
        ));
        assert!(matches!(
            bad("\"k4,m\" = 0.5\n"),
            InputsError::CorrelationOfNoInput { name } if name == "m"
        ));
        assert!(matches!(
            bad("\"k4,D2\" = 0.9\n\"k4,k6\" = 0.9\n\"D2,k6\" = -0.9\n"),
            InputsError::NotPositiveDefinite { .. }
        ));
    }
}
