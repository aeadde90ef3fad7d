//! The model `critical_speeds`: the input is one vector of the uncertain parameters in
//! SI units (the order of `--uncertain`), the output one vector [v_L, v_NL] in m/s, as
//! `bifur critical` computes them (its options, cold: every request is independent of
//! the ones before, so a reply is the same whichever worker serves it and in whatever
//! order the requests come). Gradients are the sensitivities of `bifur critical
//! --gradient`, to the uncertain parameters alone.
//!
//! `config` may hold `set` (other parameters, e.g. `{"set": {"m": 9926}}`), `v_range`
//! ([lo, hi], the speed window in m/s), `segments` (shooting segments per half period,
//! 1-64) and `max_orbits` (the branch's orbit budget); any other key is refused.

use super::protocol::{ErrorReply, vector};
use crate::api::ApiError;
use crate::api::critical::{CriticalRequest, speeds_and_gradient};
use crate::api::params::{apply, window};
use crate::critical::BranchOptions;
use crate::model::BogieParams;
use serde_json::Value;

/// The model: which parameters are its input, around which base parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct CriticalSpeedsModel {
    uncertain: Vec<String>,
    base: BogieParams,
}

/// A request's `config`, checked: the parameters with `set` applied (the inputs not yet)
/// and the analysis options.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelConfig {
    base: BogieParams,
    request: CriticalRequest,
}

/// What an evaluation computes besides the speeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Evaluation<'a> {
    /// The speeds alone.
    Values,
    /// sens^T J (J the 2 x d Jacobian of [v_L, v_NL]).
    Gradient {
        /// The output sensitivities (2).
        sens: &'a [f64],
    },
    /// J vec.
    Jacobian {
        /// The input direction (d).
        vec: &'a [f64],
    },
}

/// An evaluation's numbers.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluated {
    /// [v_L, v_NL] [m/s].
    pub speeds: [f64; 2],
    /// sens^T J (with [`Evaluation::Gradient`]).
    pub gradient_product: Vec<f64>,
    /// J vec (with [`Evaluation::Jacobian`]).
    pub jacobian_product: Vec<f64>,
}

/// The config keys a request may give.
const CONFIG_KEYS: [&str; 4] = ["set", "v_range", "segments", "max_orbits"];

impl CriticalSpeedsModel {
    /// The model's name in the protocol.
    pub const NAME: &'static str = "critical_speeds";

    /// The model of the parameters `uncertain` (settable, not derived, each once) around
    /// `base`.
    pub fn new(uncertain: &[String], base: BogieParams) -> Result<Self, ApiError> {
        if uncertain.is_empty() {
            return Err(ApiError::Input(
                "--uncertain lists no parameter: the model needs at least one input".into(),
            ));
        }
        for (i, n) in uncertain.iter().enumerate() {
            if BogieParams::default().get(n).is_none() {
                return Err(ApiError::Input(format!(
                    "--uncertain: unknown parameter '{n}' (valid names: {})",
                    BogieParams::names().join(", ")
                )));
            }
            if BogieParams::is_derived(n) {
                return Err(ApiError::Input(format!(
                    "--uncertain: '{n}' is derived from alpha and x_f and cannot be an input"
                )));
            }
            if uncertain[..i].contains(n) {
                return Err(ApiError::Input(format!(
                    "--uncertain: '{n}' is listed twice"
                )));
            }
        }
        Ok(Self {
            uncertain: uncertain.to_vec(),
            base,
        })
    }

    /// The input parameters, in order.
    pub fn inputs(&self) -> &[String] {
        &self.uncertain
    }

    /// The length of the input vector.
    pub fn input_size(&self) -> usize {
        self.uncertain.len()
    }

    /// A request's `config` checked (absent or null: the defaults).
    pub fn config(&self, config: Option<&Value>) -> Result<ModelConfig, ErrorReply> {
        let mut base = self.base.clone();
        let mut request = CriticalRequest::default();
        let Some(config) = config.filter(|c| !c.is_null()) else {
            return Ok(ModelConfig { base, request });
        };
        let object = config
            .as_object()
            .ok_or_else(|| ErrorReply::invalid("\"config\" must be a JSON object"))?;
        if let Some(key) = object.keys().find(|k| !CONFIG_KEYS.contains(&k.as_str())) {
            return Err(ErrorReply::invalid(format!(
                "config key '{key}' is not known (known: {})",
                CONFIG_KEYS.join(", ")
            )));
        }
        if let Some(set) = object.get("set") {
            let pairs = set_pairs(set)?;
            if let Some((name, _)) = pairs.iter().find(|(n, _)| self.uncertain.contains(n)) {
                return Err(ErrorReply::invalid(format!(
                    "config.set names '{name}', which is an input of the model: give it in the input vector"
                )));
            }
            apply(&mut base, &pairs)
                .map_err(|e| ErrorReply::invalid(format!("config.set: {e}")))?;
        }
        if let Some(range) = object.get("v_range") {
            let [lo, hi]: [f64; 2] = vector(Some(range), "config.v_range", 2)?
                .try_into()
                .map_err(|_| ErrorReply::invalid("config.v_range needs two speeds"))?;
            request.window =
                window(Some([lo, hi])).map_err(|e| ErrorReply::invalid(e.to_string()))?;
        }
        let count = |key: &str, lo: u64, hi: u64| -> Result<Option<usize>, ErrorReply> {
            object
                .get(key)
                .map(|v| match v.as_u64() {
                    Some(n) if (lo..=hi).contains(&n) => Ok(n as usize),
                    _ => Err(ErrorReply::invalid(format!(
                        "config.{key} = {v}: needs a whole number from {lo} to {hi}"
                    ))),
                })
                .transpose()
        };
        if let Some(s) = count("segments", 1, 64)? {
            request.branch = BranchOptions::default().with_segments(s);
        }
        if let Some(n) = count("max_orbits", 1, 1_000_000)? {
            request.branch.continuation.max_steps = n;
        }
        Ok(ModelConfig { base, request })
    }

    /// A request's `input`: one vector of `input_size` finite numbers.
    pub fn input(&self, input: Option<&Value>) -> Result<Vec<f64>, ErrorReply> {
        let outer = input.and_then(Value::as_array).ok_or_else(|| {
            ErrorReply::invalid("\"input\" must be a list of input vectors: [[...]]")
        })?;
        if outer.len() != 1 {
            return Err(ErrorReply::invalid(format!(
                "\"input\" has {} vectors; {} takes one",
                outer.len(),
                Self::NAME
            )));
        }
        vector(outer.first(), "input[0]", self.input_size())
    }

    /// Evaluates the model at `x` with `config`.
    pub fn evaluate(
        &self,
        x: &[f64],
        config: &ModelConfig,
        what: Evaluation<'_>,
    ) -> Result<Evaluated, ErrorReply> {
        let mut params = config.base.clone();
        let pairs: Vec<(&str, f64)> = self
            .uncertain
            .iter()
            .map(String::as_str)
            .zip(x.to_vec())
            .collect();
        apply(&mut params, &pairs).map_err(|e| ErrorReply::invalid(format!("input: {e}")))?;
        let names: Vec<&str> = self.uncertain.iter().map(String::as_str).collect();
        let wrt = (what != Evaluation::Values).then_some(names.as_slice());
        let (speeds, gradients) = speeds_and_gradient(&params, &config.request, wrt)?;
        let mut out = Evaluated {
            speeds,
            ..Evaluated::default()
        };
        let Some(g) = gradients else {
            return Ok(out);
        };
        // v_NL's row is needed unless its weight is zero (sens [1, 0], vec irrelevant).
        let needs_nonlinear = !matches!(what, Evaluation::Gradient { sens } if sens[1] == 0.0);
        let nonlinear = match (&g.v_nonlinear, needs_nonlinear) {
            (Ok(row), _) => row.clone(),
            (Err(_), false) => vec![0.0; g.v_linear.len()],
            (Err(why), true) => return Err(ApiError::NoGradient(why.clone()).into()),
        };
        match what {
            Evaluation::Gradient { sens } => {
                out.gradient_product = g
                    .v_linear
                    .iter()
                    .zip(&nonlinear)
                    .map(|(a, b)| sens[0] * a + sens[1] * b)
                    .collect();
            }
            Evaluation::Jacobian { vec } => {
                let dot = |row: &[f64]| row.iter().zip(vec).map(|(a, b)| a * b).sum::<f64>();
                out.jacobian_product = vec![dot(&g.v_linear), dot(&nonlinear)];
            }
            Evaluation::Values => {}
        }
        Ok(out)
    }
}

/// `config.set`: an object of parameter names and numbers.
fn set_pairs(set: &Value) -> Result<Vec<(String, f64)>, ErrorReply> {
    let object = set.as_object().ok_or_else(|| {
        ErrorReply::invalid("config.set must be an object of parameters: {\"m\": 9926}")
    })?;
    object
        .iter()
        .map(|(name, v)| match v.as_f64() {
            Some(x) => Ok((name.clone(), x)),
            None => Err(ErrorReply::invalid(format!(
                "config.set.{name} = {v} is not a number"
            ))),
        })
        .collect()
}
