//! The random inputs: independent Gaussians for parameters of the model, as they enter
//! the equations (docs/model.md, "The stochastic model", and correction 3 on k4 and D2).

use crate::model::BogieParams;
use serde::{Deserialize, Serialize};

/// One Gaussian input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaussianInput {
    /// Model parameter name (as in docs/model.md).
    pub name: String,
    /// Mean, in the parameter's unit.
    pub mean: f64,
    /// Variance, in the unit squared.
    pub variance: f64,
}

impl GaussianInput {
    /// Standard deviation.
    pub fn std(&self) -> f64 {
        self.variance.sqrt()
    }

    /// The parameter value for a standard normal z.
    pub fn value(&self, z: f64) -> f64 {
        self.mean + self.std() * z
    }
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
    /// The inputs, independent.
    pub inputs: Vec<GaussianInput>,
}

/// The names that may be uncertain in the built-in presets.
pub const PRESET_NAMES: [&str; 3] = ["k6", "k4", "D2"];

impl RandomInputs {
    /// The built-in distributions for the given parameter names (a subset of k6, k4, D2).
    pub fn preset(names: &[&str], preset: Preset) -> Result<Self, String> {
        let side_factor = match preset {
            Preset::IndependentSides => 2.0,
            Preset::CorrelatedSides => 4.0,
        };
        let mut inputs = Vec::new();
        for &name in names {
            let (mean, variance) = match name {
                // printed as is: k6 ~ N(2.71e6, 1.84e10)
                "k6" => (2.71e6, 1.84e10),
                // per side N(9.12e4, 4.15e7)
                "k4" => (2.0 * 9.12e4, side_factor * 4.15e7),
                // per side N(1.46e4, 1.07e6)
                "D2" => (2.0 * 1.46e4, side_factor * 1.07e6),
                other => {
                    return Err(format!(
                        "no built-in distribution for '{other}' (built-in: {}; use --inputs FILE.toml for others)",
                        PRESET_NAMES.join(", ")
                    ));
                }
            };
            inputs.push(GaussianInput {
                name: name.to_string(),
                mean,
                variance,
            });
        }
        Self::new(inputs)
    }

    /// Checked inputs: known parameter names, each once, finite means, positive variances.
    pub fn new(inputs: Vec<GaussianInput>) -> Result<Self, String> {
        if inputs.is_empty() {
            return Err("no uncertain parameters".into());
        }
        let valid = BogieParams::names();
        for (i, g) in inputs.iter().enumerate() {
            if !valid.contains(&g.name.as_str()) {
                return Err(format!(
                    "unknown parameter '{}' (valid names: {})",
                    g.name,
                    valid.join(", ")
                ));
            }
            if inputs[..i].iter().any(|h| h.name == g.name) {
                return Err(format!("parameter '{}' is listed twice", g.name));
            }
            if !g.mean.is_finite() {
                return Err(format!("mean of {} = {} is not finite", g.name, g.mean));
            }
            if !(g.variance.is_finite() && g.variance > 0.0) {
                return Err(format!(
                    "variance of {} = {} must be finite and positive",
                    g.name, g.variance
                ));
            }
        }
        Ok(Self { inputs })
    }

    /// Reads inputs from TOML: one table per parameter, `[k6] mean = 2.71e6  variance = 1.84e10`.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| format!("malformed TOML: {}", e.message()))?;
        let mut inputs = Vec::new();
        for (name, value) in &table {
            let t = value
                .as_table()
                .ok_or_else(|| format!("'{name}' must be a table with mean and variance"))?;
            let num = |key: &str| -> Result<f64, String> {
                match t.get(key) {
                    Some(toml::Value::Float(f)) => Ok(*f),
                    Some(toml::Value::Integer(i)) => Ok(*i as f64),
                    Some(other) => Err(format!(
                        "{name}.{key} must be a number, found {}",
                        other.type_str()
                    )),
                    None => Err(format!("{name} lacks '{key}'")),
                }
            };
            if let Some(extra) = t.keys().find(|k| *k != "mean" && *k != "variance") {
                return Err(format!(
                    "{name}: unknown key '{extra}' (expected mean, variance)"
                ));
            }
            inputs.push(GaussianInput {
                name: name.clone(),
                mean: num("mean")?,
                variance: num("variance")?,
            });
        }
        Self::new(inputs)
    }

    /// Number of inputs d.
    pub fn dim(&self) -> usize {
        self.inputs.len()
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<String> {
        self.inputs.iter().map(|g| g.name.clone()).collect()
    }

    /// The model parameters for the standard normal vector z.
    pub fn params_at(&self, base: &BogieParams, z: &[f64]) -> Result<BogieParams, String> {
        let mut p = base.clone();
        for (g, &zi) in self.inputs.iter().zip(z) {
            p.set(&g.name, g.value(zi))
                .map_err(|e| format!("at z = {z:?}: {e}"))?;
        }
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_follow_model_card() {
        let r = RandomInputs::preset(&["k6", "k4", "D2"], Preset::IndependentSides).unwrap();
        assert_eq!(r.inputs[1].mean, 1.824e5);
        assert!((r.inputs[1].variance - 8.30e7).abs() < 1e-6);
        assert!((r.inputs[2].variance - 2.14e6).abs() < 1e-6);
        assert!((r.inputs[1].std() / r.inputs[1].mean - 0.05).abs() < 0.001);
        let c = RandomInputs::preset(&["k4"], Preset::CorrelatedSides).unwrap();
        assert!((c.inputs[0].variance - 1.66e8).abs() < 1e-6);
        assert!(RandomInputs::preset(&["m"], Preset::IndependentSides).is_err());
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
        assert!(
            RandomInputs::from_toml("[k6]\nmean = 1\nvariance = 0\n")
                .unwrap_err()
                .contains("variance")
        );
        assert!(RandomInputs::from_toml("[k6]\nmean = 1\nvariance = -1\n").is_err());
        assert!(
            RandomInputs::from_toml("[k7]\nmean = 1\nvariance = 1\n")
                .unwrap_err()
                .contains("k7")
        );
        assert!(
            RandomInputs::from_toml("[k6]\nmean = 1\n")
                .unwrap_err()
                .contains("variance")
        );
        assert!(RandomInputs::from_toml("k6 = 3").is_err());
    }
}
