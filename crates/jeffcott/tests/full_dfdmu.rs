//! The full model's closed-form `df/dmu` (`FullModel::dfdmu`, used by the BDF's rank-one
//! friction Jacobian) against the affine difference `(f(mu_1) - f(mu_2)) / (mu_1 - mu_2)`,
//! exact but for rounding since the model is affine in `mu`.

use jeffcott::model::{ContactModel, FullModel};
use jeffcott::Params;

/// The closed-form `df/dmu` against `(f(1.3) - f(-0.7)) / 2` (exact but for
/// rounding: the model is affine in `mu`), in contact at several angles and twists,
/// and 0 off the stator.
#[test]
fn dfdmu_matches_the_affine_difference() {
    let m = FullModel::new(Params::default().with_mu_o(0.6)).unwrap();
    let states = [
        [1.001, 0.0, 0.0, 0.0, -20.0, 0.0],
        [0.3, -1.2, 0.7, 3.0, 1.0, -2.0],
        [-1.05, 0.4, -2.5, -1.0, 4.0, 0.5],
        [0.5, 0.2, 0.1, 1.0, 1.0, 1.0],
    ];
    for (k, y) in states.iter().enumerate() {
        let t = 0.37 * k as f64;
        let (mut a, mut b, mut d) = ([0.0; 6], [0.0; 6], [0.0; 6]);
        m.rhs_mu(t, y, 1.3, &mut a);
        m.rhs_mu(t, y, -0.7, &mut b);
        m.dfdmu(t, y, 0.3, &mut d);
        let scale = a.iter().chain(&b).fold(1.0f64, |s, v| s.max(v.abs()));
        for i in 0..6 {
            let want = (a[i] - b[i]) / 2.0;
            assert!(
                (d[i] - want).abs() <= 1e-13 * scale,
                "state {k}, row {i}: {} vs {want}",
                d[i]
            );
        }
        if y[0].hypot(y[1]) <= 1.0 {
            assert!(d.iter().all(|v| *v == 0.0));
        } else {
            assert!(d[3].abs() + d[4].abs() > 0.0);
        }
    }
}
