//! One UQ study of v_L and v_NL, as `bifur uq` runs it, from plain arguments.

use super::{ApiError, ApiResult};
use crate::model::BogieParams;
use crate::studies::inputs::{Preset, RandomInputs};
use crate::studies::multi_element::{MultiElementOptions, check_multi_element, run_multi_element};
use crate::studies::study::{
    Method, StudyOptions, StudyResult, plan_study, run_adaptive, run_plan,
};

/// What to study and how: `bifur uq`'s options.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRequest {
    /// "scm", "sparse", "mc", "qmc", "adaptive" or "multi-element".
    pub method: String,
    /// Order (scm) or level (sparse).
    pub order: usize,
    /// Samples (mc; qmc per replicate); None: the method's default.
    pub samples: Option<usize>,
    /// Seed of Monte Carlo and of the QMC shifts.
    pub seed: u64,
    /// Owen-scrambled QMC replicates (0: the plain sequence).
    pub scrambles: usize,
    /// Tolerance and node budget of the adaptive grid (multi-element: the relative change
    /// of the moments that ends it, and the analyses of one line).
    pub tolerance: f64,
    /// See `tolerance`.
    pub max_nodes: usize,
    /// The uncertain parameters.
    pub uncertain: Vec<String>,
    /// Lognormal inputs with this relative standard deviation instead of the presets.
    pub relative_std: Option<f64>,
    /// How the per-side k4 and D2 enter ("independent-sides" or "correlated-sides").
    pub preset: String,
    /// The distributions as the text of an inputs TOML file, instead of the presets.
    pub inputs_toml: Option<String>,
    /// Warm starts from neighbours' folds.
    pub warm: bool,
    /// Exclude failed points instead of failing.
    pub allow_failures: bool,
}

impl Default for StudyRequest {
    fn default() -> Self {
        let o = StudyOptions::default();
        Self {
            method: "scm".into(),
            order: o.order,
            samples: None,
            seed: o.seed,
            scrambles: StudyOptions::QMC_SCRAMBLES,
            tolerance: o.adaptive.tolerance,
            max_nodes: o.adaptive.max_nodes,
            uncertain: vec!["k6".into(), "k4".into(), "D2".into()],
            relative_std: None,
            preset: "independent-sides".into(),
            inputs_toml: None,
            warm: true,
            allow_failures: false,
        }
    }
}

/// The inputs of `request` around `base`.
fn inputs(request: &StudyRequest, base: &BogieParams) -> ApiResult<RandomInputs> {
    let names: Vec<&str> = request.uncertain.iter().map(String::as_str).collect();
    let bad = |e: crate::studies::inputs::InputsError| ApiError::Input(e.to_string());
    let preset = match request.preset.as_str() {
        "independent-sides" => Preset::IndependentSides,
        "correlated-sides" => Preset::CorrelatedSides,
        other => {
            return Err(ApiError::Input(format!(
                "preset '{other}': expected 'independent-sides' or 'correlated-sides'"
            )));
        }
    };
    let inputs = match (&request.inputs_toml, request.relative_std) {
        (Some(_), Some(_)) => {
            return Err(ApiError::Input(
                "relative_std and inputs exclude each other: the inputs give the distributions"
                    .into(),
            ));
        }
        (None, Some(cv)) => return RandomInputs::relative(&names, base, cv).map_err(bad),
        (Some(text), None) => RandomInputs::from_toml(text).map_err(bad)?,
        (None, None) => RandomInputs::preset(&names, preset).map_err(bad)?,
    };
    let printed = BogieParams::default();
    if let Some(name) = inputs
        .names()
        .into_iter()
        .find(|n| base.get(n) != printed.get(n))
    {
        return Err(ApiError::Input(format!(
            "{name} is set to {}, but it is uncertain with its own distribution, which would override it; vary it around that value with relative_std, or give its distribution in inputs",
            base.get(&name).unwrap_or(f64::NAN)
        )));
    }
    Ok(inputs)
}

/// The record `bifur uq --json` writes for `request` around `base`: a study's, or with
/// method "multi-element" the multi-element study's (its elements and boundaries).
pub fn study_record(base: &BogieParams, request: &StudyRequest) -> ApiResult<serde_json::Value> {
    let json = |e: serde_json::Error| ApiError::Input(format!("the study's record: {e}"));
    if request.method == "multi-element" {
        let inputs = inputs(request, base)?;
        let opts = MultiElementOptions::with_tolerance(request.tolerance, request.max_nodes)
            .map_err(|e| ApiError::Input(e.replace("--tolerance", "tolerance")))?;
        check_multi_element(&inputs, &opts).map_err(ApiError::Input)?;
        let r = run_multi_element(&inputs, base, &opts)?;
        return serde_json::to_value(r).map_err(json);
    }
    serde_json::to_value(run_study(base, request)?).map_err(json)
}

/// Runs the study of `request` around `base` (progress on stderr, as `bifur uq`).
pub fn run_study(base: &BogieParams, request: &StudyRequest) -> ApiResult<StudyResult> {
    let method: Method =
        serde_json::from_value(serde_json::json!(request.method)).map_err(|_| {
            ApiError::Input(format!(
                "method '{}': expected scm, sparse, mc, qmc or adaptive",
                request.method
            ))
        })?;
    let inputs = inputs(request, base)?;
    let opts = StudyOptions {
        method,
        order: request.order,
        samples: request
            .samples
            .unwrap_or(StudyOptions::default_samples(method)),
        seed: request.seed,
        scrambles: request.scrambles,
        allow_failures: request.allow_failures,
        warm_start: request.warm,
        adaptive: uq::adaptive::AdaptiveOptions {
            tolerance: request.tolerance,
            max_nodes: request.max_nodes,
        },
        ..StudyOptions::default()
    };
    opts.validate(inputs.dim())
        .map_err(|e| ApiError::Input(e.to_string()))?;
    Ok(if method == Method::Adaptive {
        run_adaptive(&inputs, base, &opts)?
    } else {
        run_plan(&plan_study(&inputs, base, &opts)?, None)?
    })
}
