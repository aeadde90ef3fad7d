//! Cross-check with a second eigenvalue implementation (LAPACK's dgeev), built only with
//! `--features lapack`: at bifur's v_L the LAPACK spectrum of the bogie's Jacobian has its
//! complex pair on the imaginary axis with bifur's Hopf frequency.
#![cfg(feature = "lapack")]

use bifur::critical::{CriticalOptions, linear_critical_speed};
use bifur::model::{Bogie, BogieParams};
use continuation::VectorField;
use continuation::eigen::eigenvalues_lapack;

#[test]
fn lapack_sees_the_hopf_pair_at_bifur_v_l() {
    let p = BogieParams::default();
    let lin = linear_critical_speed(&p, &CriticalOptions::default()).unwrap();
    let j = Bogie::new(p).jacobian_mat(&[0.0; 4], lin.v_linear);
    let pair: Vec<_> = eigenvalues_lapack(&j)
        .unwrap()
        .into_iter()
        .filter(|l| l.im.abs() > 1.0 && l.re.abs() < 1.0)
        .collect();
    assert_eq!(pair.len(), 2, "{pair:?}");
    for l in pair {
        // eigenvalues to eps |J| ~ 2e-12; the slope d Re/dv ~ 0.04 1/(m s^-1)
        assert!(l.re.abs() < 1e-9, "Re = {}", l.re);
        assert!(
            (l.im.abs() - lin.hopf_omega).abs() < 1e-9,
            "omega {} vs {}",
            l.im.abs(),
            lin.hopf_omega
        );
    }
}
