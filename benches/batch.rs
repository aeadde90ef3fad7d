//! Batch throughput: the 100 vehicles of the wide box (seed 12) analysed one after the
//! other in one process, at the options of `bifur critical` and at those of the UQ
//! studies; prints vehicles per second. `cargo bench --bench batch`.

use bifur::critical::{BranchOptions, CriticalOptions, analyze};
use bifur::studies::wide_box::random_bogies;
use std::time::Instant;

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing else.
    let bogies = random_bogies(12, 100);
    for (name, opts) in [
        ("bifur critical", BranchOptions::default()),
        ("UQ studies", BranchOptions::fold_search()),
    ] {
        let mut times = Vec::new();
        let mut failures = 0;
        for _ in 0..3 {
            let started = Instant::now();
            failures = 0;
            for (_, p) in &bogies {
                let out = analyze(p, &CriticalOptions::default(), &opts, None, &mut |_, _| {});
                failures += usize::from(out.is_err());
            }
            times.push(started.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let t = times[1];
        println!(
            "wide box, 100 vehicles at the options of {name}: {t:.3} s (median of 3), {:.1} vehicles/s, {failures} failures",
            100.0 / t
        );
    }
}
