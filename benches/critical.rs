//! Critical speeds side by side: v_L alone, v_L and v_NL by continuation of the whole
//! branch from the Hopf point (the `critical` command's work), and the ramping baseline at two rates.
//! Run with `cargo bench --bench critical`; criterion prints each time, and the ratio
//! of ramp to continuation is the comparison that matters.

use bifur::critical::warm::{WarmOptions, seed_from_branch, warm_nonlinear};
use bifur::critical::{
    BranchOptions, CriticalAnalysis, CriticalOptions, analyze, critical_speeds,
    linear_critical_speed,
};
use bifur::model::BogieParams;
use bifur::ramp::{RampOptions, ramp};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_critical(c: &mut Criterion) {
    let p = BogieParams::default();
    let opts = BranchOptions::default();
    let mut g = c.benchmark_group("critical speed");
    g.sample_size(10);
    g.bench_function("v_L (Hopf location)", |b| {
        b.iter(|| linear_critical_speed(black_box(&p), &CriticalOptions::default()).unwrap())
    });
    g.bench_function(
        "v_L + v_NL (whole branch to 1.5 v_L, lowest stable orbit)",
        |b| {
            b.iter(|| {
                critical_speeds(black_box(&p), &CriticalOptions::default(), &opts)
                    .map(|r| r.1)
                    .unwrap()
            })
        },
    );
    let fast = BranchOptions::fold_search();
    g.bench_function("v_NL (fold-search settings, as in UQ)", |b| {
        b.iter(|| {
            critical_speeds(black_box(&p), &CriticalOptions::default(), &fast)
                .map(|r| r.1)
                .unwrap()
        })
    });
    // Warm start 5 % away in k6: the neighbour's fold solved for at the new point, with
    // v_L located cold there (what a warm UQ node costs).
    let (_, nl0) = critical_speeds(&p, &CriticalOptions::default(), &fast).unwrap();
    let branch =
        match analyze(&p, &CriticalOptions::default(), &fast, None, &mut |_, _| {}).unwrap() {
            CriticalAnalysis::Found { branch, .. } => branch,
            CriticalAnalysis::NoHopf(_) => unreachable!("the printed bogie has a Hopf point"),
        };
    let seed = seed_from_branch(&p, &fast, &branch, &nl0).unwrap();
    let mut target = p.clone();
    target.k6 *= 1.05;
    let path = |s: f64| {
        let mut q = p.clone();
        q.k6 *= 1.0 + 0.05 * s;
        Ok::<_, bifur::model::ParamError>(q)
    };
    g.bench_function("v_L + v_NL warm from a neighbour 5 % away in k6", |b| {
        b.iter(|| {
            let lin =
                linear_critical_speed(black_box(&target), &CriticalOptions::default()).unwrap();
            warm_nonlinear(&seed, &path, &lin, &fast, &WarmOptions::default())
                .unwrap()
                .0
        })
    });
    for rate in [0.1, 0.01] {
        g.bench_function(format!("ramp at {rate} m/s^2"), |b| {
            b.iter(|| {
                ramp(
                    black_box(&p),
                    &RampOptions {
                        rate,
                        ..Default::default()
                    },
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_critical);
criterion_main!(benches);
