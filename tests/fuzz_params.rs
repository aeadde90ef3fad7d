//! Property-based fuzzing of the parameter input paths (`--set NAME=VALUE` and parameter
//! TOML files): no input makes them panic, and whatever they accept is a finite value in
//! the parameter's domain.

use bifur::cli::ParamArgs;
use bifur::model::BogieParams;
use proptest::prelude::*;

fn names() -> Vec<&'static str> {
    BogieParams::names()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Arbitrary --set strings: an error or a valid parameter set, never a panic.
    #[test]
    fn set_never_panics(item in "[a-zA-Z0-9_=.+\\-eEinfNa ]{0,24}") {
        let args = ParamArgs { set: vec![item], params: None };
        match args.resolve() {
            Ok(p) => prop_assert!(p.validate().is_ok()),
            Err(e) => prop_assert_eq!(e.to_string().lines().count(), 1),
        }
    }

    /// A valid name with any f64 (NaN, infinities, negatives, subnormals) is accepted
    /// exactly when the value is finite and in the parameter's domain.
    #[test]
    fn set_accepts_exactly_the_domain(idx in 0usize..20, value in prop::num::f64::ANY) {
        let name = names()[idx];
        let args = ParamArgs { set: vec![format!("{name}={value}")], params: None };
        match args.resolve() {
            Ok(p) => {
                let v = p.get(name).unwrap();
                prop_assert!(v.is_finite());
                prop_assert_eq!(v, value.to_string().parse::<f64>().unwrap());
            }
            Err(e) => {
                // Every domain admits finite positive values; only b and x_f can then still
                // clash (b < x_f), and the dead-band constants are tied by
                // beta = exp(alpha/x_f), kappa = beta alpha/x_f^2 (alpha and x_f re-derive
                // beta and kappa, which can overflow; a beta or kappa of its own breaks the
                // relation). Any other rejection would be a bug.
                let coupled = ["b", "x_f", "alpha", "beta", "kappa"].contains(&name);
                prop_assert!(
                    !(value.is_finite() && value > 0.0) || coupled,
                    "{name} = {value} rejected: {e}"
                );
                prop_assert!(e.to_string().contains(name));
            }
        }
    }

    /// Arbitrary text as a parameter file: an error naming the file, or valid parameters.
    #[test]
    fn parameter_files_never_panic(text in "[a-zA-Z0-9_=.+\\-\"\\[\\]{}#\n ]{0,80}") {
        let path = std::env::temp_dir().join(format!("bifur-fuzz-{}.toml", std::process::id()));
        std::fs::write(&path, &text).unwrap();
        let args = ParamArgs { set: vec![], params: Some(path.clone()) };
        match args.resolve() {
            Ok(p) => prop_assert!(p.validate().is_ok()),
            Err(e) => prop_assert_eq!(e.to_string().lines().count(), 1),
        }
    }
}
