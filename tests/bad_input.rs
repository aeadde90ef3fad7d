//! The table of bad inputs: each one gives a single line on stderr naming the bad value,
//! exit code 2, no panic, and no output file left behind.

use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bifur-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn every_bad_input_is_one_line_naming_it_with_exit_code_2() {
    let write = |name: &str, text: &str| {
        let p = tmp(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let malformed = write("malformed.toml", "k4 = [1, 2\n");
    let unknown = write("unknown.toml", "k44 = 1.0\n");
    let string = write("string.toml", "k4 = \"stiff\"\n");
    let zero_var = write("zero_var.toml", "[k6]\nmean = 2.7e6\nvariance = 0\n");
    let neg_var = write("neg_var.toml", "[k4]\nmean = 1.8e5\nvariance = -5\n");
    let neg_std = write(
        "neg_std.toml",
        "[k6]\ndistribution = \"lognormal\"\nmean = 2.7e6\nstd = -1\n",
    );
    let flipped = write(
        "flipped.toml",
        "[k4]\ndistribution = \"uniform\"\nlower = 2e5\nupper = 1.5e5\n",
    );
    let nonexistent = write("k7.toml", "[k7]\nmean = 1\nstd = 0.1\n");
    let negative = write("negative.toml", "[k4]\nmean = 1.8e5\nstd = 9e4\n");
    let family = write("gamma.toml", "[k6]\ndistribution = \"gamma\"\nmean = 1\n");
    let correlated = write(
        "correlated.toml",
        "[k4]\nmean = 1.8e5\nstd = 9e3\n[D2]\nmean = 2.9e4\nstd = 1.4e3\n[correlation]\n\"k4,D2\" = 0.5\n",
    );
    let lognormal_k4 = write(
        "lognormal_k4.toml",
        "[k4]\ndistribution = \"lognormal\"\nmean = 1.8e5\nstd = 9e3\n",
    );
    let out = tmp("out.svg").to_string_lossy().into_owned();
    let json = tmp("out.json").to_string_lossy().into_owned();
    let png = tmp("fig2.png").to_string_lossy().into_owned();
    let bad_dir = "/nonexistent-dir/x.svg";
    let table: Vec<(Vec<&str>, &str)> = vec![
        (vec!["critical", "--set", "k7=1"], "k7"),
        (vec!["critical", "--set", "k4=abc"], "abc"),
        (vec!["critical", "--set", "k4=inf"], "inf"),
        (vec!["critical", "--set", "k4=NaN"], "NaN"),
        (vec!["critical", "--set", "m=-4963"], "m = -4963"),
        (vec!["critical", "--set", "I=0"], "I = 0"),
        (vec!["critical", "--set", "k6=-1"], "k6 = -1"),
        (vec!["critical", "--set", "b=0.02"], "b = 0.02"),
        (vec!["critical", "--set", "k4"], "k4"),
        (vec!["critical", "--params", &malformed], "malformed"),
        (vec!["critical", "--params", &unknown], "k44"),
        (vec!["critical", "--params", &string], "k4"),
        (
            vec!["critical", "--params", "/nonexistent/p.toml"],
            "/nonexistent/p.toml",
        ),
        (vec!["critical", "--segments", "0"], "--segments 0"),
        (vec!["critical", "--v-range", "80,60"], "--v-range 80,60"),
        (vec!["critical", "--v-range", "-5,60"], "--v-range -5,60"),
        (vec!["critical", "--v-range", "60"], "--v-range '60'"),
        (vec!["critical", "--max-orbits", "0"], "--max-orbits 0"),
        (vec!["critical", "--verify-time", "-1"], "--verify-time -1"),
        (vec!["critical", "--set", "beta=1.1"], "exp(alpha/x_f)"),
        (vec!["critical", "--set", "x_f=1e-9"], "overflow"),
        (vec!["diagram", "--v-range", "0,10"], "--v-range 0,10"),
        (vec!["diagram", "--out", &png], "give it a .svg name"),
        (vec!["simulate", "--v", "-5", "--t-end", "1"], "--v -5"),
        (vec!["simulate"], "--v <V> --t-end <T_END>"),
        (
            vec!["uq", "--method", "foo"],
            "[possible values: scm, sparse, mc, qmc, adaptive, multi-element]",
        ),
        (vec!["uq", "--json", &png], "give it a .json name"),
        (vec!["critical", "--segments", "65"], "--segments 65"),
        (
            vec!["simulate", "--v", "0", "--t-end", "1", "--out", &out],
            "--v 0",
        ),
        (
            vec!["simulate", "--v", "-5", "--t-end", "1", "--out", &out],
            "-5",
        ),
        (vec!["simulate", "--v", "abc", "--t-end", "1"], "abc"),
        (
            vec!["simulate", "--v", "60", "--t-end", "0", "--out", &out],
            "--t-end 0",
        ),
        (
            vec!["simulate", "--v", "60", "--t-end", "1", "--x0", "1,2"],
            "--x0",
        ),
        (
            vec!["simulate", "--v", "60", "--t-end", "1", "--x0", "0,0,x,0"],
            "'x'",
        ),
        (
            vec!["simulate", "--v", "60", "--t-end", "1", "--dt", "2"],
            "--dt 2",
        ),
        (
            vec!["simulate", "--v", "60", "--t-end", "1", "--out", bad_dir],
            bad_dir,
        ),
        (
            vec!["diagram", "--v-min", "80", "--v-max", "50", "--out", &out],
            "--v-min 80",
        ),
        (vec!["diagram", "--v-min", "-1", "--out", &out], "-1"),
        (vec!["diagram", "--out", bad_dir], bad_dir),
        (
            vec![
                "diagram",
                "--out",
                &out,
                "--json",
                "/nonexistent-dir/f.json",
            ],
            "/nonexistent-dir/f.json",
        ),
        (vec!["ramp", "--rate", "0"], "--rate 0"),
        (vec!["ramp", "--threshold", "nan"], "--threshold"),
        (vec!["ramp", "--v-start", "0.5"], "--v-start 0.5"),
        (vec!["uq", "--order", "0", "--json", &json], "--order 0"),
        (vec!["uq", "--order", "99"], "--order 99"),
        (
            vec!["uq", "--method", "mc", "--samples", "0"],
            "--samples 0",
        ),
        (
            vec!["uq", "--method", "mc", "--samples", "1"],
            "--samples 1",
        ),
        (vec!["uq", "--method", "bogus"], "bogus"),
        (vec!["uq", "--uncertain", "k6,m"], "'m'"),
        (vec!["uq", "--inputs", &zero_var], "variance of k6 = 0"),
        (vec!["uq", "--inputs", &neg_var], "variance of k4 = -5"),
        (vec!["uq", "--params", "k6,k4"], "--uncertain k6,k4"),
        (
            vec!["uq", "--json", "/nonexistent-dir/uq.json"],
            "/nonexistent-dir/uq.json",
        ),
        (
            vec![
                "uq",
                "eval",
                "--plan",
                "/nonexistent/plan.json",
                "--shard",
                "1/2",
                "--out",
                &json,
            ],
            "/nonexistent/plan.json",
        ),
        (
            vec![
                "uq", "eval", "--plan", &malformed, "--shard", "3/2", "--out", &json,
            ],
            "--shard '3/2'",
        ),
        (
            vec!["uq", "merge", "/nonexistent/part-1.json"],
            "/nonexistent/part-1.json",
        ),
        (vec!["table1", "--mc-samples", "0"], "--mc-samples 0"),
        (vec!["gpc", "--order", "0", "--out", &out], "--order 0"),
        (vec!["gpc", "--v", "-1", "--json", &json], "-1"),
        (
            vec!["curve", "--param", "k7", "--from", "1", "--to", "2"],
            "k7",
        ),
        (
            vec!["curve", "--param", "beta", "--from", "1", "--to", "2"],
            "beta",
        ),
        (
            vec!["curve", "--param", "k6", "--from", "3e6", "--to", "2e6"],
            "--from 3000000",
        ),
        (
            vec!["curve", "--param", "k6", "--from", "-1e6", "--to", "2e6"],
            "k6 = -1000000",
        ),
        (
            vec![
                "curve", "--param", "k6", "--from", "2e6", "--to", "3e6", "--at", "4e6",
            ],
            "--at 4000000",
        ),
        (
            vec![
                "curve", "--param", "k6", "--from", "2e6", "--to", "3e6", "--at", "x",
            ],
            "'x'",
        ),
        (
            vec![
                "curve", "--param", "k6", "--from", "2e6", "--to", "3e6", "--points", "1",
            ],
            "--points 1",
        ),
        (
            vec![
                "curve", "--param", "k6", "--from", "2e6", "--to", "3e6", "--out", &png,
            ],
            "png",
        ),
        (vec!["uq", "--inputs", &neg_std], "std = -1"),
        (vec!["uq", "--inputs", &flipped], "lower = 200000"),
        (vec!["uq", "--inputs", &nonexistent], "'k7'"),
        (vec!["uq", "--inputs", &negative], "negative"),
        (vec!["uq", "--inputs", &family], "'gamma'"),
        (
            vec!["uq", "--method", "qmc", "--samples", "500"],
            "--samples 500",
        ),
        (
            vec!["uq", "--method", "sparse", "--order", "5"],
            "--order 5",
        ),
        (vec!["table1", "--qmc-samples", "250"], "--qmc-samples 250"),
        (vec!["risk", "--speeds", "70:50:1"], "--speeds '70:50:1'"),
        (vec!["risk", "--speeds", "50:75"], "--speeds '50:75'"),
        (vec!["risk", "--risk", "1.5"], "--risk 1.5"),
        (vec!["risk", "--method", "mc"], "--method MC"),
        (vec!["risk", "--order", "1"], "--order 1"),
        (vec!["risk", "--samples", "10"], "--samples 10"),
        (vec!["risk", "--check-speeds", "60,x"], "'x'"),
        (vec!["risk", "--out", &png], "png"),
        (
            vec!["sensitivity", "--relative-std", "-0.1"],
            "--relative-std -0.1",
        ),
        (
            vec!["sensitivity", "--isotropic-level", "5"],
            "--isotropic-level 5",
        ),
        (vec!["sensitivity", "--tolerance", "0"], "--tolerance 0"),
        (vec!["sensitivity", "--inputs", &correlated], "independent"),
        (
            vec!["uq", "--method", "adaptive", "--tolerance", "0"],
            "--tolerance 0",
        ),
        (
            vec!["uq", "plan", "--method", "adaptive", "--out", &json],
            "--method adaptive",
        ),
        (
            vec!["uq", "--method", "adaptive", "--checkpoint", "/tmp/x"],
            "--checkpoint",
        ),
        (
            vec!["uq", "--method", "multi-element", "--checkpoint", "/tmp/x"],
            "--checkpoint does not apply to --method multi-element",
        ),
        (
            vec!["uq", "--method", "multi-element", "--tolerance", "-1"],
            "--tolerance -1 must be finite and positive",
        ),
        (
            vec!["uq", "--method", "multi-element", "--split", "lambda"],
            "--split lambda is not an uncertain input (they are k6, k4, D2)",
        ),
        (
            vec![
                "uq",
                "plan",
                "--method",
                "multi-element",
                "--out",
                "/tmp/p.json",
            ],
            "--method multi-element has no plan of nodes",
        ),
        (
            vec![
                "uq",
                "--method",
                "multi-element",
                "--json",
                "/tmp/f.json",
                "--out",
                "/tmp/f.svg",
            ],
            "is where --out /tmp/f.svg writes the figure's numbers",
        ),
        (
            vec!["risk", "--method", "multi-element", "--out", "/tmp/r.svg"],
            "the multi-element risk has no figure here",
        ),
        (
            vec!["risk", "--method", "adaptive"],
            "--method adaptive sparse grid",
        ),
        (
            vec!["uq", "--uncertain", "m,k7", "--relative-std", "0.05"],
            "'k7'",
        ),
        (
            vec!["uq", "--uncertain", "m", "--relative-std=-0.05"],
            "-0.05",
        ),
        (
            vec!["risk", "--inputs", &neg_std, "--relative-std", "0.05"],
            "exclude each other",
        ),
        (vec!["uq", "--set", "k6=2e6"], "k6 = 2000000"),
        (vec!["risk", "--set", "D2=3e4"], "D2 = 30000"),
        (vec!["gpc", "--set", "k4=1e5"], "k4 = 100000"),
        (vec!["table1", "--set", "k6=2e6"], "k6 = 2000000"),
        (vec!["uq-figures", "--set", "D2=1e4"], "D2 = 10000"),
        (
            vec!["sensitivity", "--inputs", &lognormal_k4, "--set", "k4=1e5"],
            "k4 = 100000",
        ),
        (vec!["frobnicate"], "frobnicate"),
    ];
    assert!(table.len() >= 30);
    for (args, must_name) in &table {
        let _ = std::fs::remove_file(&out);
        let _ = std::fs::remove_file(&json);
        let o = Command::new(env!("CARGO_BIN_EXE_bifur"))
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{args:?}: not one line:\n{stderr}"
        );
        assert!(
            stderr.contains(must_name),
            "{args:?}: '{}' does not name '{must_name}'",
            stderr.trim_end()
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(
            !PathBuf::from(&out).exists() && !PathBuf::from(&json).exists(),
            "{args:?} left an output file"
        );
    }
}
