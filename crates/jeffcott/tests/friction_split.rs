//! The structure an IMEX split of the full model by its friction term relies on
//! (`examples/imex_w1.rs`, README's W1 section): `f = f0 + mu d` with `d = df/dmu`
//! ([`ContactModel::dfdmu`], affine: `tests/full_dfdmu.rs`), where `d` has zero position
//! rows and depends on the positions (and `t`) only, `v_rel` (Eq. 17) is linear in the
//! velocities with position-dependent coefficients, so that
//! `v_rel(y + s d) = v_rel(y) + s grad_v_rel(y) . d(y)` exactly, and
//! `grad_v_rel . d = -F_n [1 + (m_f - m_t q)(R/delta - m_b q) / (1 - m_b m_t)]`,
//! `q = (x cos beta + y sin beta) / rho`, is negative for the default parameters (friction
//! opposes slip: the implicit stage's scalar equation has one root).

use jeffcott::model::{ContactModel, FullModel};
use jeffcott::Params;

const STATES: [[f64; 6]; 4] = [
    [1.001, 0.0, 0.0, 0.0, -20.0, 0.0],
    [0.3, -1.2, 0.7, 3.0, 1.0, -2.0],
    [-1.05, 0.4, -2.5, -1.0, 4.0, 0.5],
    [0.8, 0.75, 1.9, -6.0, 2.0, 3.0],
];

fn model() -> FullModel {
    FullModel::new(Params::default().with_mu_o(0.6)).unwrap()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `d` has zero position rows, does not change when only the velocities do, and is 0 off
/// the stator.
#[test]
fn d_has_zero_position_rows_and_depends_on_positions_only() {
    let m = model();
    for (k, y) in STATES.iter().enumerate() {
        let t = 0.37 * k as f64;
        let mut d = [0.0; 6];
        m.dfdmu(t, y, 0.0, &mut d);
        assert_eq!(&d[..3], &[0.0; 3], "state {k}");
        assert!(d[3].abs() + d[4].abs() > 0.0, "state {k} is in contact");
        let mut moved = *y;
        moved[3] += 7.0;
        moved[4] -= 3.0;
        moved[5] += 11.0;
        let mut d2 = [0.0; 6];
        m.dfdmu(t, &moved, 0.0, &mut d2);
        assert_eq!(d, d2, "state {k}");
        let mut off = *y;
        let r = y[0].hypot(y[1]);
        off[0] *= 0.9 / r;
        off[1] *= 0.9 / r;
        m.dfdmu(t, &off, 0.0, &mut d2);
        assert_eq!(d2, [0.0; 6], "state {k} moved inside the clearance");
    }
}

/// Along `d` the slip speed is exactly linear, with slope `grad_v_rel . d`, and that slope
/// is the closed form above, negative.
#[test]
fn v_rel_is_linear_along_d_with_the_closed_form_negative_slope() {
    let m = model();
    let p = m.params().clone();
    for (k, y) in STATES.iter().enumerate() {
        let t = 0.37 * k as f64;
        let (mut d, mut g) = ([0.0; 6], [0.0; 6]);
        m.dfdmu(t, y, 0.0, &mut d);
        m.grad_v_rel(y, &mut g);
        let slope = dot(&g, &d);
        let rho = y[0].hypot(y[1]);
        let f_n = p.kappa * (rho - 1.0);
        let (sb, cb) = (p.omega * t + y[2]).sin_cos();
        let q = (y[0] * cb + y[1] * sb) / rho;
        let want = -f_n
            * (1.0 + (p.m_f - p.m_t * q) * (p.r_over_delta - p.m_b * q) / (1.0 - p.m_b * p.m_t));
        assert!(
            (slope - want).abs() <= 1e-13 * want.abs(),
            "state {k}: {slope} vs {want}"
        );
        assert!(slope < 0.0, "state {k}: {slope}");
        let v0 = m.v_rel(y);
        for s in [-3e-3, 1e-4, 0.02] {
            let ys: Vec<f64> = y.iter().zip(&d).map(|(a, b)| a + s * b).collect();
            let lin = v0 + s * slope;
            assert!(
                (m.v_rel(&ys) - lin).abs() <= 1e-13 * (v0.abs() + (s * slope).abs() + 1.0),
                "state {k}, s = {s}: {} vs {lin}",
                m.v_rel(&ys)
            );
        }
    }
}
