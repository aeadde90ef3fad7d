//! The bogie model against an independent implementation (tests/data/test_vectors.json,
//! copied from shared/spec), its analytic Jacobian against central differences in every
//! contact regime, and its symmetry.

use bifur::model::{Bogie, BogieParams, flange_force};
use continuation::VectorField;
use nalgebra::DMatrix;
use serde_json::Value;

fn vectors() -> Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/test_vectors.json"
    ))
    .expect("test vectors");
    serde_json::from_str(&text).expect("valid JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// |a - b| <= 1e-9 max(|b|, floor): docs/model.md expects agreement to 1e-9 relative; the
/// floor keeps exact zeros of the reference from demanding zero error.
fn close(a: f64, b: f64, floor: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(floor),
        "{what}: {a:e} vs reference {b:e}"
    );
}

#[test]
fn parameters_match_the_reference_implementation() {
    let v = vectors();
    let p = BogieParams::default();
    let names = [("lam", "lambda"), ("xf", "x_f")];
    for (key, value) in v["params"].as_object().unwrap() {
        let name = names
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, n)| *n)
            .unwrap_or(key);
        assert_eq!(p.get(name), value.as_f64(), "parameter {key}");
    }
}

#[test]
fn right_hand_side_and_derivatives_match_reference_states() {
    let v = vectors();
    let bogie = Bogie::new(BogieParams::default());
    for (label, s) in v["states"].as_object().unwrap() {
        let x = floats(&s["x"]);
        let speed = s["v"].as_f64().unwrap();
        let f = bogie.eval_vec(&x, speed);
        let f_ref = floats(&s["f"]);
        let fscale = f_ref.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        for i in 0..4 {
            close(
                f[i],
                f_ref[i],
                1e-6 * fscale.max(1e-12),
                &format!("{label}: f[{i}]"),
            );
        }
        let j = bogie.jacobian_mat(&x, speed);
        for (r, row) in s["J"].as_array().unwrap().iter().enumerate() {
            let row = floats(row);
            let rscale = row.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            for c in 0..4 {
                close(
                    j[(r, c)],
                    row[c],
                    1e-6 * rscale,
                    &format!("{label}: J[{r}][{c}]"),
                );
            }
        }
        let mut fv = [0.0; 4];
        bogie.dfdp(&x, speed, &mut fv);
        let fv_ref = floats(&s["fv"]);
        let vscale = fv_ref.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        for i in 0..4 {
            close(
                fv[i],
                fv_ref[i],
                1e-6 * vscale.max(1e-12),
                &format!("{label}: df/dv[{i}]"),
            );
        }
        let c = bogie.contact(&x, speed);
        for (i, xi) in floats(&s["creepages"]).iter().enumerate() {
            close(
                c.creepages[i],
                *xi,
                1e-12,
                &format!("{label}: creepage {i}"),
            );
        }
        let u = floats(&s["u"]);
        close(c.creep1.u, u[0], 1e-12, &format!("{label}: u1"));
        close(c.creep2.u, u[1], 1e-12, &format!("{label}: u2"));
        for (w, (force, key)) in [(c.creep1, "creep1"), (c.creep2, "creep2")]
            .iter()
            .enumerate()
        {
            let r = floats(&s[*key]);
            close(force.fx, r[0], 1e-9, &format!("{label}: Fx{w}"));
            close(force.fy, r[1], 1e-9, &format!("{label}: Fy{w}"));
        }
        for (ft, key) in [(c.flange_front, "FT_front"), (c.flange_rear, "FT_rear")] {
            let r = floats(&s[key]);
            close(ft.0, r[0], 1e-12, &format!("{label}: {key}"));
            close(ft.1, r[1], 1e-9, &format!("{label}: {key}'"));
        }
    }
}

#[test]
fn flange_law_matches_reference_table() {
    let v = vectors();
    let p = BogieParams::default();
    for row in v["FT_table"].as_array().unwrap() {
        let r = floats(row);
        let (f, df) = flange_force(r[0], &p);
        close(f, r[1], 1e-12, &format!("FT({})", r[0]));
        close(df, r[2], 1e-9, &format!("FT'({})", r[0]));
    }
}

/// Regime of a state, so the test can show it covers each one.
fn regimes(bogie: &Bogie, x: &[f64], v: f64) -> (bool, bool, bool) {
    let p = bogie.params();
    let ha = p.h * p.a;
    let args = [x[0] + ha * x[1], x[0] - ha * x[1]];
    let c = bogie.contact(x, v);
    let flange = args.iter().any(|a| a.abs() >= p.b);
    let dead_band = args.iter().any(|a| a.abs() > 0.7 * p.b && a.abs() < p.b);
    let saturated = c.creep1.u >= 3.0 || c.creep2.u >= 3.0;
    (flange, dead_band, saturated)
}

/// Central differences with steps 1e-6 of each component's scale (mm for positions,
/// cm/s for velocities): truncation ~h^2 f'''/6 and round-off ~1e-16 |f| / h stay below
/// 1e-6 of the row's largest entry, which is the tolerance. States within 10 steps of a
/// kink of the laws (|arg| = b, u = 3), where differences straddle it, are skipped.
#[test]
fn analytic_jacobian_matches_central_differences_in_all_regimes() {
    let bogie = Bogie::new(BogieParams::default());
    let p = bogie.params();
    let scale = [1e-3, 1e-3, 1e-2, 1e-2, 1.0];
    let mut seed: u64 = 0x2545F4914F6CDD1D;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let (mut n_flange, mut n_dead, mut n_sat, mut n_checked) = (0, 0, 0, 0);
    for i in 0..600 {
        let amp = [0.004, 0.0095, 0.012][i % 3];
        let x = [amp * rnd(), 0.004 * rnd(), 0.2 * rnd(), 0.2 * rnd()];
        let v = 40.0 + 40.0 * (rnd() + 1.0);
        let ha = p.h * p.a;
        let near_kink = [x[0] + ha * x[1], x[0] - ha * x[1]]
            .iter()
            .any(|a| (a.abs() - p.b).abs() < 1e-8)
            || {
                let c = bogie.contact(&x, v);
                (c.creep1.u - 3.0).abs() < 1e-5 || (c.creep2.u - 3.0).abs() < 1e-5
            };
        if near_kink {
            continue;
        }
        let (fl, db, sat) = regimes(&bogie, &x, v);
        n_flange += fl as usize;
        n_dead += db as usize;
        n_sat += sat as usize;
        n_checked += 1;
        let j = bogie.jacobian_mat(&x, v);
        let mut fv = [0.0; 4];
        bogie.dfdp(&x, v, &mut fv);
        for c in 0..5 {
            let h = 1e-6 * scale[c];
            let (mut xp, mut xm) = (x, x);
            let (mut vp, mut vm) = (v, v);
            if c < 4 {
                xp[c] += h;
                xm[c] -= h;
            } else {
                vp += h;
                vm -= h;
            }
            let (fp, fm) = (bogie.eval_vec(&xp, vp), bogie.eval_vec(&xm, vm));
            for r in 0..4 {
                let num = (fp[r] - fm[r]) / (2.0 * h);
                let ana = if c < 4 { j[(r, c)] } else { fv[r] };
                let row_scale = (0..4)
                    .map(|k| (j[(r, k)] * scale[k]).abs())
                    .fold(0.0, f64::max)
                    / scale[c];
                assert!(
                    (num - ana).abs() <= 1e-6 * row_scale.max(ana.abs()) + 1e-9,
                    "x = {x:?}, v = {v}: d f{r}/d z{c} analytic {ana:e} vs FD {num:e}"
                );
            }
        }
    }
    assert!(
        n_flange > 30 && n_dead > 30 && n_sat > 30,
        "coverage: flange {n_flange}, dead band {n_dead}, saturated {n_sat}"
    );
    assert!(n_checked > 500);
}

/// The vector field is odd: f(-x) = -f(x) (the bogie and track are symmetric). Exact in
/// floating point away from x = 0, where F_T(0) = 3e-10 N breaks it by construction.
#[test]
fn vector_field_is_odd() {
    let bogie = Bogie::new(BogieParams::default());
    for x in [
        [0.001, -0.0002, 0.01, 0.003],
        [0.0093, 0.0001, -0.08, 0.03],
        [0.004, 0.002, 0.1, -0.2],
        [-0.0088, 0.00025, 0.0, 0.01],
    ] {
        let neg = [-x[0], -x[1], -x[2], -x[3]];
        let (f, g) = (bogie.eval_vec(&x, 63.0), bogie.eval_vec(&neg, 63.0));
        for i in 0..4 {
            assert!(
                (f[i] + g[i]).abs() <= 1e-15 * f[i].abs(),
                "component {i}: {} vs {}",
                f[i],
                g[i]
            );
        }
    }
}

/// The model's affine parts are its equations: at random states (flange contact and
/// saturated creep included) the Jacobian's dependence on k4, D2, k6 is exactly A_q
/// (J(x; q) - J(x; q = 0) = q A_q, since f is linear in each), f(x; q) - f(x; q = 0) =
/// q A_q x, the kinematic rows are K, and with k4 = D2 = k6 = 0 the rest of f outside
/// `nonlinear_rows` is K x. Tolerance 1e-12 relative: rounding only.
#[test]
fn affine_parts_are_the_equations() {
    let base = BogieParams::default();
    let parts = Bogie::new(base.clone()).affine_parts();
    let mut zero = base.clone();
    for (name, _) in &parts.suspension {
        zero.set(name, 0.0).unwrap();
    }
    let (full, bare) = (Bogie::new(base.clone()), Bogie::new(zero.clone()));
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..50 {
        let x = [0.012 * next(), 0.01 * next(), 0.2 * next(), 0.2 * next()];
        let v = 60.0 + 20.0 * next();
        let (jf, jb) = (full.jacobian_mat(&x, v), bare.jacobian_mat(&x, v));
        let mut sum = nalgebra::DMatrix::zeros(4, 4);
        for (name, a) in &parts.suspension {
            sum += a * base.get(name).unwrap();
        }
        let d = &jf - &jb - &sum;
        assert!(d.amax() <= 1e-12 * jf.amax(), "{d}");
        let (ff, fb) = (full.eval_vec(&x, v), bare.eval_vec(&x, v));
        let xs = nalgebra::DVector::from_column_slice(&x);
        let fx = &sum * &xs;
        let kx = &parts.kinematics * &xs;
        for r in 0..4 {
            assert!(
                (ff[r] - fb[r] - fx[r]).abs() <= 1e-12 * ff[r].abs().max(1.0),
                "row {r}"
            );
            if !parts.nonlinear_rows.contains(&r) {
                assert_eq!(fb[r], kx[r], "row {r} is kinematic");
                for c in 0..4 {
                    assert_eq!(jf[(r, c)], parts.kinematics[(r, c)]);
                }
            }
        }
    }
}

/// The pieces of the flange law (`VectorField::eval_on`): on its own piece each state
/// gets the field itself, bit for bit (the switching functions mark flange contact of
/// each wheelset on either side); held to the other piece beyond the clearance b, a state
/// gets the other law extended: the linear spring k0 (|x| - delta) below b, the dead
/// band's exp(-alpha / (|x| - x_f)) - beta - kappa |x| above it.
#[test]
fn each_piece_of_the_flange_law_is_its_side_s_law_extended() {
    use continuation::Piece;
    let p = BogieParams::default();
    let bogie = Bogie::new(p.clone());
    let ha = p.h * p.a;
    let v = 70.0;
    let mut s = [0.0; 4];
    for (q1, q2) in [
        (0.0, 0.0),
        (p.b - 1e-6, 0.0),
        (p.b + 1e-6, 0.0),
        (-p.b - 2e-4, 1e-3),
        (3e-3, 2.2e-3),
    ] {
        let x = [q1, q2, 0.05, -0.01];
        bogie.switching(&x, v, &mut s);
        let (w1, w2) = (q1 + ha * q2, q1 - ha * q2);
        assert_eq!(s[0] >= 0.0 || s[1] >= 0.0, w1.abs() >= p.b, "{x:?}");
        assert_eq!(s[2] >= 0.0 || s[3] >= 0.0, w2.abs() >= p.b, "{x:?}");
        let own = Piece::of(&s);
        let (mut f, mut g) = ([0.0; 4], [0.0; 4]);
        bogie.eval(&x, v, &mut f);
        bogie.eval_on(own, &x, v, &mut g);
        assert_eq!(f, g, "{x:?}");
        let (mut j1, mut j2) = (DMatrix::zeros(4, 4), DMatrix::zeros(4, 4));
        let (mut fp1, mut fp2) = ([0.0; 4], [0.0; 4]);
        bogie.eval_with_derivatives(&x, v, &mut f, &mut j1, &mut fp1);
        bogie.eval_with_derivatives_on(own, &x, v, &mut g, &mut j2, &mut fp2);
        assert_eq!((f, fp1), (g, fp2), "{x:?}");
        assert_eq!(j1, j2, "{x:?}");
    }
    // Front wheelset 1 um inside the clearance, held to the contact piece: f differs from
    // the field by the difference of the two laws there, through q1'' = -F_T / m and
    // q2'' = -h a F_T / I (the rear wheelset lies at the same place here, q2 = 0).
    let x = [p.b - 1e-6, 0.0, 0.0, 0.0];
    let contact = Piece(0b0101);
    let (mut f, mut g) = ([0.0; 4], [0.0; 4]);
    bogie.eval(&x, v, &mut f);
    bogie.eval_on(contact, &x, v, &mut g);
    let dead = flange_force(x[0], &p).0;
    let spring = p.k0 * (x[0] - p.delta);
    let expected = -2.0 * (spring - dead) / p.m;
    assert!(
        (g[2] - f[2] - expected).abs() < 1e-9 * expected.abs(),
        "q1'' {} against {} + {expected}",
        g[2],
        f[2]
    );
    // The dead band's law held past its pole x_f is NaN (a step that reaches it fails),
    // and up to the pole it is the finite, steep extension.
    let beyond = bifur::model::flange_force_on(false, -(p.x_f + 1e-7), &p);
    assert!(beyond.0.is_nan() && beyond.1.is_nan(), "{beyond:?}");
    let before = bifur::model::flange_force_on(false, p.x_f - 2e-6, &p);
    assert!(before.0.is_finite() && before.0 > 1e4, "{before:?}");
}
