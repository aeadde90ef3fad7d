//! Critical speeds side by side: v_L alone, v_NL by continuation from the Hopf point to
//! the fold (the `critical` command's work), and the ramping baseline at two rates.
//! Run with `cargo bench --bench critical`; criterion prints each time, and the ratio
//! of ramp to continuation is the comparison that matters.

use bifur::critical::{
    BranchOptions, CriticalOptions, linear_critical_speed, nonlinear_critical_speed,
};
use bifur::model::BogieParams;
use bifur::ramp::{RampOptions, ramp};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn critical_speeds(c: &mut Criterion) {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let opts = BranchOptions::default();
    let mut g = c.benchmark_group("critical speed");
    g.sample_size(10);
    g.bench_function("v_L (Hopf location)", |b| {
        b.iter(|| linear_critical_speed(black_box(&p), &CriticalOptions::default()).unwrap())
    });
    g.bench_function("v_NL (continuation, Hopf to fold)", |b| {
        b.iter(|| nonlinear_critical_speed(black_box(&p), &lin, &opts, 1.0).unwrap())
    });
    let fast = BranchOptions::fold_search();
    g.bench_function("v_NL (fold-search settings, as in UQ)", |b| {
        b.iter(|| nonlinear_critical_speed(black_box(&p), &lin, &fast, 1.0).unwrap())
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

criterion_group!(benches, critical_speeds);
criterion_main!(benches);
