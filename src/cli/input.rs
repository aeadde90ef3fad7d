//! User input shared by the subcommands: parameter overrides (`--set NAME=VALUE`,
//! `--params FILE.toml`) and checked numbers. Every failure is an [`InputError`], which
//! the binary reports on one line with exit code 2.

use super::choices::PresetArg;
use crate::model::BogieParams;
use crate::studies::inputs::RandomInputs;
use clap::Args;
use std::fmt;
use std::path::PathBuf;

/// Bad user input: the message names the offending value.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Parameter overrides: a TOML file first, then each `--set` in order.
#[derive(Debug, Clone, Default, Args)]
pub struct ParamArgs {
    /// Override a model parameter by its docs/model.md name, e.g. --set k4=2e5 (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// TOML file of parameter overrides, one `name = value` per line, e.g. `k6 = 2.6e6`.
    #[arg(long = "params", value_name = "FILE.toml")]
    pub params: Option<PathBuf>,
}

impl ParamArgs {
    /// The default parameters with the overrides applied and the result validated.
    pub fn resolve(&self) -> Result<BogieParams, InputError> {
        let mut p = BogieParams::default();
        if let Some(path) = &self.params {
            let text = std::fs::read_to_string(path).map_err(|e| {
                let s = path.to_string_lossy();
                let names = BogieParams::names();
                let hint = if s.split(',').all(|n| names.contains(&n.trim())) {
                    format!(" (--params takes a TOML file of overrides; for uncertain parameters use --uncertain {s})")
                } else {
                    String::new()
                };
                InputError(format!(
                    "cannot read parameter file '{}': {e}{hint}",
                    path.display()
                ))
            })?;
            apply_toml(&mut p, &text)
                .map_err(|e| InputError(format!("parameter file '{}': {e}", path.display())))?;
        }
        for item in &self.set {
            let (name, value) = parse_assignment(item)?;
            p.set(name, value)
                .map_err(|e| InputError(format!("--set {item}: {e}")))?;
        }
        p.validate().map_err(|e| InputError(e.to_string()))?;
        Ok(p)
    }
}

/// Splits `NAME=VALUE` and parses VALUE as a finite number.
pub fn parse_assignment(item: &str) -> Result<(&str, f64), InputError> {
    let (name, value) = item.split_once('=').ok_or_else(|| {
        InputError(format!(
            "--set '{item}' is not of the form NAME=VALUE (e.g. --set k4=2e5)"
        ))
    })?;
    let name = name.trim();
    let value = parse_number(value.trim())
        .map_err(|why| InputError(format!("--set {item}: value '{}' {why}", value.trim())))?;
    Ok((name, value))
}

/// Parses a finite number, or says why not.
pub fn parse_number(s: &str) -> Result<f64, &'static str> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err("is not finite"),
        Err(_) => Err("is not a number"),
    }
}

/// Applies a flat TOML table of `name = number` overrides.
pub fn apply_toml(p: &mut BogieParams, text: &str) -> Result<(), String> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| format!("malformed TOML: {}", e.message()))?;
    for (name, value) in &table {
        let v = match value {
            toml::Value::Float(f) => *f,
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(format!(
                    "'{name}' must be a number, found {}",
                    other.type_str()
                ));
            }
        };
        p.set(name, v).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A comma-separated list of positive speeds for `flag` (`--speed 58,60`), naming the
/// first entry that is none.
pub fn positive_speeds(flag: &str, list: &str) -> Result<Vec<f64>, InputError> {
    list.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v > 0.0)
                .ok_or_else(|| {
                    InputError(format!(
                        "{flag} '{list}': '{}' is not a positive speed",
                        s.trim()
                    ))
                })
        })
        .collect()
}

/// A checked `--risk R`: a probability strictly between 0 and 1 (or none).
pub fn risk_level(risk: Option<f64>) -> Result<Option<f64>, InputError> {
    match risk {
        Some(r) if !(r > 0.0 && r < 1.0) => Err(InputError(format!(
            "--risk {r} is invalid: it must lie strictly between 0 and 1"
        ))),
        r => Ok(r),
    }
}

/// A checked positive, finite number for a flag (`--v`, `--t-end`, ...).
pub fn positive(flag: &str, value: f64) -> Result<f64, InputError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(InputError(format!(
            "{flag} {value} is invalid: it must be finite and positive"
        )))
    }
}

/// Parses a comma-separated list of `N` finite numbers (e.g. `--x0 0.005,0,0,0`).
pub fn parse_vector<const N: usize>(flag: &str, s: &str) -> Result<[f64; N], InputError> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(InputError(format!(
            "{flag} '{s}' must have {N} comma-separated numbers, found {}",
            parts.len()
        )));
    }
    let mut out = [0.0; N];
    for (o, part) in out.iter_mut().zip(&parts) {
        *o = parse_number(part)
            .map_err(|why| InputError(format!("{flag} '{s}': '{part}' {why}")))?;
    }
    Ok(out)
}

/// Checks the optional `--json` (data) and `--out` (SVG figure) paths of a figure
/// command.
pub fn check_figure_paths(
    json: Option<&std::path::Path>,
    svg: Option<&std::path::Path>,
) -> Result<(), InputError> {
    if let Some(p) = json {
        check_output_path("--json", p, "json")?;
    }
    if let Some(p) = svg {
        check_output_path("--out", p, "svg")?;
    }
    Ok(())
}

/// Checks before any work that an output file can be written: its name ends in `.ext`
/// (the format the command writes: a .png name for an SVG is refused), its directory
/// exists and accepts a new file (probed with a temporary file that is removed again).
pub fn check_output_path(flag: &str, path: &std::path::Path, ext: &str) -> Result<(), InputError> {
    let given = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if given != ext {
        return Err(InputError(format!(
            "{flag} '{}': this file is written as {}; give it a .{ext} name",
            path.display(),
            ext.to_uppercase()
        )));
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if path.is_dir() {
        return Err(InputError(format!(
            "{flag} '{}' is a directory, not a file",
            path.display()
        )));
    }
    let probe = dir.join(format!(".bifur-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| {
        InputError(format!(
            "{flag} '{}' cannot be written: {e}",
            path.display()
        ))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Creates an output directory given by `flag`, or says why not.
pub fn create_out_dir(flag: &str, dir: &std::path::Path) -> Result<(), InputError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| InputError(format!("cannot create {flag} '{}': {e}", dir.display())))
}

/// A checked number of shooting segments (1 to 64).
pub fn segments(m: usize) -> Result<usize, InputError> {
    if (1..=64).contains(&m) {
        Ok(m)
    } else {
        Err(InputError(format!(
            "--segments {m} is invalid: it must be between 1 and 64"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assignments_and_numbers() {
        assert_eq!(parse_assignment("k4=2e5").unwrap(), ("k4", 2e5));
        assert!(parse_assignment("k4").is_err());
        assert!(parse_assignment("k4=abc").unwrap_err().0.contains("abc"));
        assert!(
            parse_assignment("k4=inf")
                .unwrap_err()
                .0
                .contains("not finite")
        );
        assert!(parse_assignment("k4=NaN").is_err());
        assert_eq!(
            parse_vector::<4>("--x0", "1,2,3,4").unwrap(),
            [1.0, 2.0, 3.0, 4.0]
        );
        assert!(parse_vector::<4>("--x0", "1,2,3").is_err());
        assert!(positive("--v", 0.0).is_err());
        assert!(positive("--v", -3.0).unwrap_err().0.contains("-3"));
    }

    #[test]
    fn toml_overrides() {
        let mut p = BogieParams::default();
        apply_toml(&mut p, "k4 = 2.0e5\nm = 5000\n").unwrap();
        assert_eq!((p.k4, p.m), (2.0e5, 5000.0));
        assert!(apply_toml(&mut p, "k7 = 1.0").unwrap_err().contains("k7"));
        assert!(
            apply_toml(&mut p, "k4 = \"x\"")
                .unwrap_err()
                .contains("number")
        );
        assert!(
            apply_toml(&mut p, "k4 = ")
                .unwrap_err()
                .contains("malformed")
        );
        assert!(
            apply_toml(&mut p, "m = -5.0")
                .unwrap_err()
                .contains("m = -5")
        );
    }
}

/// The speed window of the critical-speed search, shared by the commands that compute
/// critical speeds.
#[derive(Debug, Clone, Default, Args)]
pub struct WindowArgs {
    /// Speed window LO,HI [m/s] (0 < LO < HI): the Hopf point of the trivial solution is
    /// searched in it, and the periodic branch is followed in [LO, min(HI, 1.5 v_L)].
    /// Default 5,300.
    #[arg(long = "v-range", value_name = "LO,HI", allow_hyphen_values = true)]
    pub v_range: Option<String>,
}

impl WindowArgs {
    /// The critical-speed options with this window.
    pub fn options(&self) -> Result<crate::critical::CriticalOptions, InputError> {
        let mut o = crate::critical::CriticalOptions::default();
        if let Some(s) = &self.v_range {
            let [lo, hi] = parse_vector::<2>("--v-range", s)?;
            if !(lo > 0.0 && hi > lo) {
                return Err(InputError(format!(
                    "--v-range {s}: needs 0 < LO < HI [m/s]"
                )));
            }
            o.v_min = lo;
            o.v_max = hi;
        }
        Ok(o)
    }
}

/// The figure outputs shared by the commands that draw one: its numbers as JSON and the
/// figure as SVG (docs/cli.md lists each command's JSON fields).
#[derive(Debug, Clone, Default, Args)]
pub struct FigureArgs {
    /// Write every number behind the figure as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<PathBuf>,
    /// Write the figure as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub out: Option<PathBuf>,
}

impl FigureArgs {
    /// Checks both paths before any work ([`check_figure_paths`]).
    pub fn check(&self) -> Result<(), InputError> {
        check_figure_paths(self.json.as_deref(), self.out.as_deref())
    }
}

/// The random inputs of `risk` and `reliability`: the paper's presets, or any parameters
/// lognormal around their values, or a TOML file of distributions.
#[derive(Debug, Clone, Args)]
pub struct RandomInputArgs {
    /// Uncertain parameters, comma-separated: from k6, k4, D2 with the presets, any with
    /// --relative-std.
    #[arg(long = "uncertain", default_value = "k6,k4,D2")]
    pub uncertain: String,
    /// Make the --uncertain parameters lognormal with this standard deviation relative to
    /// their values, instead of the presets.
    #[arg(long = "relative-std", allow_negative_numbers = true)]
    pub relative_std: Option<f64>,
    /// How the per-side k4 and D2 enter the equations (docs/model.md, correction 3).
    #[arg(long, value_enum, default_value = "independent-sides")]
    pub preset: PresetArg,
    /// TOML file of distributions instead of the presets (see `bifur uq --help`).
    #[arg(long, value_name = "FILE.toml")]
    pub inputs: Option<PathBuf>,
}

impl RandomInputArgs {
    /// The inputs around `base` (see `uq::resolve_inputs`).
    pub fn resolve(&self, base: &BogieParams) -> Result<RandomInputs, InputError> {
        super::uq::resolve_inputs(
            &self.uncertain,
            self.preset.into(),
            self.inputs.as_ref(),
            self.relative_std,
            base,
        )
    }
}

/// How a study's points are evaluated, shared by `uq` and `table1`.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct EvaluationArgs {
    /// Exclude points whose analysis fails (reported in the output) instead of stopping.
    #[arg(long = "allow-failures")]
    pub allow_failures: bool,
    /// Trace every point's branch from its Hopf point instead of starting v_NL from the
    /// neighbouring point's folds (slower; the results agree to 1e-8 m/s).
    #[arg(long)]
    pub cold: bool,
}

/// A progress reporter for long branch traces: after the first second, one line on
/// stderr per second (also when stderr is not a terminal, so logs show it).
pub fn orbit_progress(label: &'static str) -> impl FnMut(usize, f64) {
    let start = std::time::Instant::now();
    let mut last = start;
    move |step, v| {
        if last.elapsed().as_secs_f64() >= 1.0 {
            eprintln!(
                "  {label}: orbit {step}, v = {v:.4} m/s, {:.0} s elapsed",
                start.elapsed().as_secs_f64()
            );
            last = std::time::Instant::now();
        }
    }
}
