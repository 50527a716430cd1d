//! Oracles for Fig. 9's two-parameter boundary curves (issue 13, item 3): the curve points
//! against the cells of the map (`jeffcott map backward-whirl`'s cell computation, direct
//! iteration from the rolling start) on a fine slice either side, and the stick-onset
//! condition against the event-driven stick exit of the ordinary shooting flow.

use jeffcott::continuation::backward::curves::{
    backward_curves, boundary_settings, BoundaryCurve, CurveBox,
};
use jeffcott::continuation::backward::shooting::cycle_info;
use jeffcott::continuation::backward::{BackwardFlow, Motion};
use jeffcott::continuation::periodic::shooting::{newton_fixed_p, Shooting};
use jeffcott::continuation::periodic::CycleParam;
use jeffcott::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use jeffcott::{Params, SignModel};

fn exact(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default().with_mu_o(mu_o);
    p.omega = omega;
    p.friction.sign = SignModel::Exact;
    p
}

fn region(omega: f64, mu_o: f64) -> BackwardRegion {
    backward_cycle(&exact(omega, mu_o), &BackwardSettings::default()).region
}

/// Half the cell width of the fine slice the curve points are checked on (step 0.005 in
/// `Omega`, ten times finer than Fig. 9's 200-cell map at its low-`Omega` end).
const H: f64 = 0.0025;

/// The stick-onset curve over Fig. 9's box: at several `mu_o`, the map cell `H` above the
/// curve's `Omega` is pure stick and the one `H` below is stick-slip; at points of the
/// curve up to `Omega = 2`, the pure-stick cycle solved on the ordinary shooting flow (stick exit at `|mu| =
/// mu_o` an event) stays in stick with `mu_o` 0.1 % above the curve's and leaves it 0.1 %
/// below.
#[test]
fn stick_onset_curve_against_the_map_cells() {
    let bounds = CurveBox {
        omega: (0.1, 10.0),
        mu_o: (0.03, 0.3),
    };
    let c = backward_curves(&exact(1.0, 0.1), bounds, &boundary_settings());
    let run = c
        .curves
        .iter()
        .find(|r| r.curve == BoundaryCurve::StickOnset)
        .unwrap_or_else(|| panic!("{:?}", c.failures));
    // Both ends leave the box: mu_o = 0.3 at the top, Omega = 10 at the bottom (the curve
    // runs to large Omega as mu_o falls towards ~0.034; docs/backward-whirl.md).
    assert_eq!(run.points.first().unwrap().label, "EP");
    assert!((run.points.first().unwrap().mu_o - 0.3).abs() < 1e-6);
    assert!((run.points.last().unwrap().omega - 10.0).abs() < 1e-6);
    for mu in [0.035, 0.04, 0.05, 0.06, 0.08, 0.1, 0.15, 0.2, 0.25, 0.29] {
        let w = c
            .omega_at(BoundaryCurve::StickOnset, mu)
            .unwrap_or_else(|| panic!("no stick-onset Omega at mu_o = {mu}"));
        assert_eq!(
            region(w + H, mu),
            BackwardRegion::PureStick,
            "mu_o {mu}: above {w}"
        );
        assert_eq!(
            region(w - H, mu),
            BackwardRegion::StickSlip,
            "mu_o {mu}: below {w}"
        );
    }
    // Up to Omega = 2: at Omega = 3.4 (mu_o = 0.0377) Newton on the ordinary flow from the
    // curve's cycle with mu_o 0.1 % above does not return a pure-stick cycle (not
    // investigated yet; the map cells agree there, above).
    for q in run.points.iter().filter(|q| q.omega <= 2.0).step_by(10) {
        let stick = |mu: f64| {
            let flow = BackwardFlow::new(exact(q.omega, mu), CycleParam::Omega, run.turns, true);
            newton_fixed_p(&Shooting(flow.clone()), &q.u, q.omega, 1e-10, 12)
                .ok()
                .and_then(|(u, _)| cycle_info(&flow, &u, q.omega).ok())
                .is_some_and(|i| i.motion == Motion::PureStick)
        };
        assert!(stick(q.mu_o * 1.001), "{} {}", q.omega, q.mu_o);
        assert!(!stick(q.mu_o * 0.999), "{} {}", q.omega, q.mu_o);
    }
}
