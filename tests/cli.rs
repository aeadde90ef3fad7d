//! The `bifur` binary as a user meets it: JSON keys, files written, and bad input
//! answered by one line naming the bad value, with exit code 2 and no output file.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bifur(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(args)
        .output()
        .expect("run bifur")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bifur-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn critical_json_has_the_documented_keys() {
    let out = bifur(&["critical", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let vl = v["v_linear"].as_f64().unwrap();
    let omega = v["hopf_omega"].as_f64().unwrap();
    let period = v["hopf_period"].as_f64().unwrap();
    assert!((vl - 66.746).abs() < 1e-3, "{vl}");
    assert!((period * omega - 2.0 * std::f64::consts::PI).abs() < 1e-12);
    assert_eq!(v["params"]["k4"].as_f64(), Some(182300.0));
    let vnl = v["v_nonlinear"].as_f64().unwrap();
    assert!(vnl > 60.0 && vnl < vl, "{vnl}");
    assert!(v["fold_period"].as_f64().unwrap() > 0.4);
    assert!(v["fold_amplitude_q1"].as_f64().unwrap() > 0.008);
    assert_eq!(v["hopf_kind"].as_str(), Some("subcritical"));
    assert!(v["lyapunov_coefficient"].as_f64().unwrap() > 0.0);
    assert_eq!(v["params"]["I"].as_f64(), Some(8135.0));
    assert_eq!(v["case"].as_str(), Some("fold"));
    let folds = v["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 1);
    assert_eq!(folds[0]["v"].as_f64(), Some(vnl));
    assert_eq!(folds[0]["stable_after"].as_bool(), Some(true));
    assert!(v["branch_window"][1].as_f64().unwrap() >= 1.5 * vl - 1e-9);
    assert!(v["verification"].is_null());
}

/// No Hopf point in the window is a physical outcome: exit 0, v_linear null, the reason.
#[test]
fn no_hopf_point_is_reported_not_failed() {
    let out = bifur(&["critical", "--json", "--set", "k4=1e8"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["v_linear"].is_null() && v["v_nonlinear"].is_null());
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.contains("stable over the whole range [5, 300]"),
        "{reason}"
    );
    // A window that ends below v_L says the same for that window.
    let out = bifur(&["critical", "--json", "--v-range", "10,40"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["v_linear"].is_null());
    assert!(v["reason"].as_str().unwrap().contains("[10, 40]"));
}

/// --verify reports what the simulations saw, and the verdict, in the JSON.
#[test]
fn verify_reports_the_simulations() {
    let out = bifur(&["critical", "--json", "--verify", "--verify-time", "200"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ver = &v["verification"];
    assert_eq!(ver["verified"].as_bool(), Some(true), "{ver}");
    let vnl = v["v_nonlinear"].as_f64().unwrap();
    assert!(ver["above"]["v"].as_f64().unwrap() > vnl);
    assert!(ver["below"]["v"].as_f64().unwrap() < vnl);
    assert!(ver["above"]["final_amplitude_q1"].as_f64().unwrap() > 0.008);
    assert!(ver["below"]["final_amplitude_q1"].as_f64().unwrap() < 1e-3);
    assert_eq!(ver["above"]["t_end"].as_f64(), Some(200.0));
}

/// The orbit budget stops the branch with exit code 1 and says where it was.
#[test]
fn the_orbit_budget_is_an_explicit_failure() {
    let out = bifur(&["critical", "--max-orbits", "5"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("orbit budget of 5 orbits") && err.contains("v = "),
        "{err}"
    );
}

#[test]
fn overrides_reach_the_model() {
    let base = bifur(&["critical", "--json"]);
    let stiff = bifur(&["critical", "--json", "--set", "k6=2.9e6"]);
    let f = tmp("soft.toml");
    std::fs::write(&f, "k6 = 2.5e6\n").unwrap();
    let soft = bifur(&["critical", "--json", "--params", f.to_str().unwrap()]);
    let get = |o: &Output| {
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["v_linear"]
            .as_f64()
            .unwrap()
    };
    let (b, s, w) = (get(&base), get(&stiff), get(&soft));
    assert!(
        s != b && w != b && (s - b).signum() == -(w - b).signum(),
        "{w} {b} {s}"
    );
    let later = bifur(&[
        "critical",
        "--json",
        "--params",
        f.to_str().unwrap(),
        "--set",
        "k6=2.9e6",
    ]);
    assert_eq!(get(&later), s, "--set applies after --params");
}

fn assert_input_error(args: &[&str], must_name: &str) {
    let out = bifur(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {stderr}"
    );
    assert!(
        stderr.contains(must_name),
        "{args:?}: '{stderr}' does not name '{must_name}'"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bad_input_is_one_line_with_exit_code_2() {
    let bad_toml = tmp("bad.toml");
    std::fs::write(&bad_toml, "k4 = [1, 2\n").unwrap();
    let unknown_toml = tmp("unknown.toml");
    std::fs::write(&unknown_toml, "k44 = 1.0\n").unwrap();
    let b = bad_toml.to_str().unwrap();
    let u = unknown_toml.to_str().unwrap();
    assert_input_error(&["critical", "--set", "k7=1"], "k7");
    assert_input_error(&["critical", "--set", "k7=1"], "k4, k6");
    assert_input_error(&["critical", "--set", "k4=abc"], "abc");
    assert_input_error(&["critical", "--set", "k4=inf"], "inf");
    assert_input_error(&["critical", "--set", "k4=NaN"], "NaN");
    assert_input_error(&["critical", "--set", "m=-4963"], "-4963");
    assert_input_error(&["critical", "--set", "k4"], "k4");
    assert_input_error(&["critical", "--params", b], "bad.toml");
    assert_input_error(&["critical", "--params", u], "k44");
    assert_input_error(
        &["critical", "--params", "/nonexistent/p.toml"],
        "/nonexistent/p.toml",
    );
    assert_input_error(&["simulate", "--v", "0", "--t-end", "1"], "--v 0");
    assert_input_error(&["simulate", "--v", "-5", "--t-end", "1"], "-5");
    assert_input_error(&["simulate", "--v", "abc", "--t-end", "1"], "abc");
    assert_input_error(&["simulate", "--v", "60", "--t-end", "0"], "--t-end");
    assert_input_error(
        &["simulate", "--v", "60", "--t-end", "1", "--x0", "1,2"],
        "--x0",
    );
    assert_input_error(
        &["simulate", "--v", "60", "--t-end", "1", "--x0", "0,0,x,0"],
        "'x'",
    );
    assert_input_error(
        &["simulate", "--v", "60", "--t-end", "1", "--dt", "2"],
        "--dt",
    );
    assert_input_error(&["frobnicate"], "frobnicate");
    assert_input_error(&["diagram", "--v-min", "80", "--v-max", "50"], "--v-min 80");
    assert_input_error(&["diagram", "--v-min", "-1"], "-1");
    assert_input_error(&["critical", "--segments", "0"], "--segments 0");
    assert_input_error(&["ramp", "--rate", "0"], "--rate 0");
    assert_input_error(&["ramp", "--threshold", "nan"], "--threshold");
}

#[test]
fn bad_input_leaves_no_output_file() {
    let svg = tmp("never.svg");
    let _ = std::fs::remove_file(&svg);
    let out = bifur(&[
        "simulate",
        "--v",
        "-1",
        "--t-end",
        "1",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!svg.exists());
}

#[test]
fn simulate_writes_csv_and_a_labelled_svg() {
    let (svg, csv) = (tmp("ts.svg"), tmp("ts.csv"));
    let out = bifur(&[
        "simulate",
        "--v",
        "70",
        "--t-end",
        "2",
        "--dt",
        "0.05",
        "--out",
        svg.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t_s,q1_m,q2_rad,q1dot_m_per_s,q2dot_rad_per_s")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 41);
    assert_eq!(rows[0], vec![0.0, 0.005, 0.0, 0.0, 0.0]);
    assert!((rows[40][0] - 2.0).abs() < 1e-12);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "time t [s]",
        "lateral displacement q1 [mm]",
        "yaw angle q2 [mrad]",
        "v = 70 m/s",
    ] {
        assert!(svg_text.contains(label), "SVG lacks '{label}'");
    }
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["critical", "simulate", "diagram", "ramp"] {
        let out = bifur(&[sub, "--help"]);
        assert!(out.status.success());
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("--set"),
            "{sub} --help"
        );
    }
}

#[test]
fn diagram_writes_a_labelled_svg_and_its_json() {
    let (svg, json) = (tmp("fig2.svg"), tmp("fig2.json"));
    let out = bifur(&[
        "diagram",
        "--out",
        svg.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "--v-min",
        "60",
        "--v-max",
        "70",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "speed v [m/s]",
        "amplitude max |q1| [mm]",
        "Hopf v_L = 66.746 m/s",
        "fold v_NL = 63.881 m/s",
        "hunting orbits, unstable",
    ] {
        assert!(text.contains(label), "SVG lacks '{label}'");
    }
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!((d["v_nonlinear"].as_f64().unwrap() - 63.8807).abs() < 1e-3);
    assert!(d["branch"]["orbits"].as_array().unwrap().len() > 10);
}

#[test]
fn ramp_reports_a_speed_below_the_fold() {
    let out = bifur(&["ramp", "--rate", "0.1", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let drop = v["v_drop"].as_f64().unwrap();
    assert!(drop > 55.0 && drop < 63.88, "{drop}");
}

#[test]
fn uq_rejects_bad_input() {
    let zero_var = tmp("zero_var.toml");
    std::fs::write(&zero_var, "[k6]\nmean = 2.7e6\nvariance = 0\n").unwrap();
    assert_input_error(&["uq", "--order", "0"], "--order 0");
    assert_input_error(&["uq", "--order", "99"], "--order 99");
    assert_input_error(&["uq", "--method", "mc", "--samples", "1"], "--samples 1");
    assert_input_error(&["uq", "--method", "bogus"], "bogus");
    assert_input_error(&["uq", "--uncertain", "k6,m"], "'m'");
    assert_input_error(&["uq", "--params", "k6,k4"], "--uncertain k6,k4");
    assert_input_error(&["uq", "--inputs", zero_var.to_str().unwrap()], "variance");
    assert_input_error(
        &["uq", "--inputs", "/nonexistent.toml"],
        "/nonexistent.toml",
    );
    assert_input_error(&["table1", "--mc-samples", "0"], "--mc-samples 0");
}

#[test]
fn uq_json_has_the_documented_keys() {
    let json = tmp("uq.json");
    let out = bifur(&[
        "uq",
        "--method",
        "scm",
        "--order",
        "2",
        "--uncertain",
        "k4",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["method"], "scm");
    assert_eq!(v["params"][0], "k4");
    assert_eq!(v["evaluations"], 3);
    for key in ["v_linear", "v_nonlinear"] {
        assert!(v[key]["mean"].as_f64().unwrap() > 60.0);
        assert!(v[key]["variance"].as_f64().unwrap() > 0.0);
        assert!((v[key]["sobol_first"]["k4"].as_f64().unwrap() - 1.0).abs() < 1e-12);
        assert!(v[key]["sobol_total"]["k4"].is_number());
    }
    assert_eq!(v["nodes"].as_array().unwrap().len(), 3);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("v_NL") && stdout.contains("Sobol"),
        "{stdout}"
    );
}

/// A state far outside the model's range of validity warns; every written file is named
/// on stderr.
#[test]
fn far_states_warn_and_written_files_are_named() {
    let csv = tmp("far.csv");
    let out = bifur(&[
        "simulate",
        "--v",
        "50",
        "--t-end",
        "0.01",
        "--x0",
        "1000,0,0,0",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning") && err.contains("flange clearances"),
        "{err}"
    );
    assert!(err.contains(&format!("wrote {}", csv.display())), "{err}");
    let near = bifur(&[
        "simulate",
        "--v",
        "50",
        "--t-end",
        "0.01",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(!String::from_utf8_lossy(&near.stderr).contains("warning"));
}

/// `bifur params` lists every parameter with unit, default and meaning, marks the derived
/// ones, and `--stochastic` the distributions the UQ commands use.
#[test]
fn params_lists_every_parameter_and_the_distributions() {
    let out = bifur(&["params", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let list = v["parameters"].as_array().unwrap();
    let defaults = bifur::model::BogieParams::default();
    assert_eq!(list.len(), bifur::model::BogieParams::names().len());
    for p in list {
        let name = p["name"].as_str().unwrap();
        assert_eq!(p["default"].as_f64(), defaults.get(name), "{name}");
        assert!(
            !p["unit"].as_str().unwrap().is_empty() && !p["meaning"].as_str().unwrap().is_empty()
        );
        assert_eq!(
            p["derived"].as_bool(),
            Some(name == "beta" || name == "kappa"),
            "{name}"
        );
    }
    let s = bifur(&["params", "--stochastic", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&s.stdout).unwrap();
    let k4 = v["inputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["name"] == "k4")
        .unwrap()
        .clone();
    assert_eq!(k4["distribution"].as_str(), Some("normal"));
    assert_eq!(k4["mean"].as_f64(), Some(1.824e5));
    assert!((k4["std"].as_f64().unwrap().powi(2) / 8.30e7 - 1.0).abs() < 1e-15);
}

/// Output into a pipe whose reader has gone (`bifur ... | head -1`) ends the process
/// without a panic message. `simulate` to stdout writes far more than a pipe's buffer
/// (60,001 CSV lines), so the writes after the reader closes fail.
#[cfg(target_os = "linux")]
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["simulate", "--v", "50", "--t-end", "60", "--dt", "0.001"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `bifur critical` parses by its own subcommand's parser first (`Cli::from_env`): the
/// results, help and errors are those of the full parser.
#[test]
fn critical_parses_as_the_full_command_line_does() {
    let full = bifur(&["critical", "--help"]);
    assert!(full.status.success());
    let help = String::from_utf8_lossy(&full.stdout);
    assert!(help.contains("Usage: bifur critical [OPTIONS]"), "{help}");
    assert!(help.contains("v_L, the linear critical speed"), "{help}");
    let bad = bifur(&["critical", "--v-range", "5"]);
    assert_eq!(bad.status.code(), Some(2));
    let over = bifur(&[
        "critical",
        "--set",
        "k4=2e5",
        "--v-range",
        "5,120",
        "--json",
    ]);
    assert!(
        over.status.success(),
        "{}",
        String::from_utf8_lossy(&over.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&over.stdout).unwrap();
    assert_eq!(json["params"]["k4"], 2e5);
}

/// Every subcommand's --help shows its full description (the long text of its
/// arguments), -h the one line of `bifur --help`.
#[test]
fn every_subcommand_s_long_help_is_shown() {
    for c in [
        "critical",
        "curve",
        "diagram",
        "ramp",
        "simulate",
        "uq",
        "table1",
        "uq-figures",
        "grids",
        "risk",
        "sensitivity",
        "gpc",
        "params",
    ] {
        let long = String::from_utf8(bifur(&[c, "--help"]).stdout).unwrap();
        let short = String::from_utf8(bifur(&[c, "-h"]).stdout).unwrap();
        let (l, s) = (long.lines().next().unwrap(), short.lines().next().unwrap());
        assert_ne!(l, s, "{c}: --help shows the short description");
        assert!(long.len() > short.len() + 200, "{c}: {l}");
    }
}
