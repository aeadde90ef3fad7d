//! Time integration of the bogie against the stability the linear analysis predicts:
//! decay below v_NL, growth to hunting above v_L, and coexistence (bistability) between.

use bifur::model::BogieParams;
use bifur::simulate::simulate;

fn late_amplitude(v: f64, x0: [f64; 4], t_end: f64) -> (f64, [f64; 4]) {
    let ts = simulate(&BogieParams::default(), v, x0, t_end, 0.01).unwrap();
    let tail = ts.x.len() - 500;
    let amp = ts.x[tail..].iter().map(|x| x[0].abs()).fold(0.0, f64::max);
    (amp, *ts.x.last().unwrap())
}

#[test]
fn decay_below_and_hunting_above_the_critical_speeds() {
    // 60 m/s is below both critical speeds: a 1 mm disturbance dies out.
    let (amp, _) = late_amplitude(60.0, [0.001, 0.0, 0.0, 0.0], 100.0);
    assert!(amp < 1e-9, "60 m/s: {amp}");
    // 70 m/s is above v_L = 66.75: the same disturbance grows into flange-contact hunting.
    let (amp, hunting) = late_amplitude(70.0, [0.001, 0.0, 0.0, 0.0], 60.0);
    assert!(amp > 0.0085 && amp < 0.0095, "70 m/s: {amp}");
    // 65 m/s is between v_NL and v_L: a small disturbance decays, the hunting orbit persists.
    let (small, _) = late_amplitude(65.0, [1e-4, 0.0, 0.0, 0.0], 150.0);
    assert!(small < 1e-5, "65 m/s small: {small}");
    let (big, _) = late_amplitude(65.0, hunting, 100.0);
    assert!(big > 0.008, "65 m/s from hunting: {big}");
}
