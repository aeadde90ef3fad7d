//! Large studies: a run killed by a real signal resumes from its checkpoint without
//! recomputing or losing a point, and a study split into shards evaluated by separate
//! processes merges into the single run's result. Both compare the JSON results exactly
//! (every key and value; only `wall_time_s` differs between runs by nature).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime};

fn bifur() -> Command {
    Command::new(env!("CARGO_BIN_EXE_bifur"))
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("bifur-scale-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn result_without_wall_time(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

const STUDY: [&str; 8] = [
    "uq",
    "--method",
    "mc",
    "--samples",
    "60",
    "--uncertain",
    "k6,k4",
    "--seed",
];

fn node_files(d: &Path) -> Vec<(PathBuf, SystemTime)> {
    let mut v: Vec<(PathBuf, SystemTime)> = std::fs::read_dir(d)
        .map(|it| {
            it.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("node-"))
                .map(|e| (e.path(), e.metadata().unwrap().modified().unwrap()))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
#[cfg(unix)]
fn killed_run_resumes_from_its_checkpoint() {
    let d = dir("resume");
    let (ck, out, reference) = (
        d.join("ck"),
        d.join("resumed.json"),
        d.join("reference.json"),
    );
    let status = bifur()
        .args(STUDY)
        .arg("3")
        .arg("--json")
        .arg(&reference)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());

    let mut child = bifur()
        .args(STUDY)
        .arg("3")
        .arg("--checkpoint")
        .arg(&ck)
        .arg("--json")
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The run is frozen (SIGSTOP) the moment 8 points are on disk, so that the kill
    // lands with a known set of finished points: the listing is polled without a pause,
    // and a directory listing takes far less time than a point's analysis, so the run
    // cannot finish between two polls.
    let start = Instant::now();
    while node_files(&ck).len() < 8 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint files appeared"
        );
        std::thread::yield_now();
    }
    let pid = i32::try_from(child.id()).unwrap();
    // SAFETY: sending a signal to our own child process, which has not been waited for.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGSTOP) }, 0);
    let before = node_files(&ck);
    child.kill().unwrap(); // SIGKILL: no chance to clean up
    child.wait().unwrap();
    assert_eq!(node_files(&ck), before, "a frozen run wrote on");
    assert!(
        (8..60).contains(&before.len()),
        "{} of 60 points were done when the run was killed",
        before.len()
    );
    assert!(!out.exists(), "a killed run left a result file");

    let status = bifur()
        .args(STUDY)
        .arg("3")
        .arg("--checkpoint")
        .arg(&ck)
        .arg("--json")
        .arg(&out)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let after = node_files(&ck);
    assert_eq!(after.len(), 60);
    for (path, time) in &before {
        let now = after
            .iter()
            .find(|(p, _)| p == path)
            .expect("a finished point was lost")
            .1;
        assert_eq!(now, *time, "{} was recomputed", path.display());
    }
    assert_eq!(
        result_without_wall_time(&out),
        result_without_wall_time(&reference)
    );

    // the directory now belongs to this study: another study is refused
    let other = bifur()
        .args(STUDY)
        .arg("4")
        .arg("--checkpoint")
        .arg(&ck)
        .output()
        .unwrap();
    assert!(!other.status.success());
    assert!(String::from_utf8_lossy(&other.stderr).contains("different study"));
}

#[test]
fn shards_in_separate_processes_merge_into_the_single_run() {
    let d = dir("shards");
    let (plan, single, merged) = (
        d.join("plan.json"),
        d.join("single.json"),
        d.join("merged.json"),
    );
    let study = ["--method", "scm", "--order", "2", "--uncertain", "k6,D2"];
    assert!(
        bifur()
            .arg("uq")
            .args(study)
            .arg("--json")
            .arg(&single)
            .stdout(Stdio::null())
            .status()
            .unwrap()
            .success()
    );
    assert!(
        bifur()
            .args(["uq", "plan"])
            .args(study)
            .arg("--out")
            .arg(&plan)
            .status()
            .unwrap()
            .success()
    );
    let children: Vec<_> = (1..=3)
        .map(|i| {
            bifur()
                .args(["uq", "eval", "--plan"])
                .arg(&plan)
                .arg("--shard")
                .arg(format!("{i}/3"))
                .arg("--out")
                .arg(d.join(format!("part-{i}.json")))
                .stderr(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let parts: Vec<PathBuf> = (1..=3).map(|i| d.join(format!("part-{i}.json"))).collect();
    let out = bifur()
        .args(["uq", "merge"])
        .args(&parts)
        .arg("--json")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        result_without_wall_time(&merged),
        result_without_wall_time(&single)
    );
    // an incomplete set of parts is refused
    let out = bifur()
        .args(["uq", "merge"])
        .args(&parts[..2])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing"));
}
