//! The closed-form growth of the limit-cycle decision (`maps::unstable_manifold`): the
//! second-order unstable manifold against its own invariance (the defect's order), the
//! closed-form growth against the integrated one, and the decision with either start.

use jeffcott::friction::FrictionLaw;
use jeffcott::maps::limit_cycle::{hopf_outcome, CycleOutcome, CycleSettings};
use jeffcott::maps::torsion::{torsion_cell, TorsionOptions, TorsionRegion};
use jeffcott::maps::unstable_manifold::UnstableManifold;
use jeffcott::maps::{GridAxis, LawFamily, MapBase, MuM};
use jeffcott::model::{Regularised, RigidContactModel};
use jeffcott::ode::{dop853::Dop853, integrate, Options, OutputTimes};
use jeffcott::{Params, SignModel};
use nalgebra::Complex;

/// The figures' bases (exact friction, as the maps): Fig. 6(a), 6(b), 8.
fn base(fig: &str) -> MapBase {
    let mut p = Params::default().with_sign(SignModel::Exact);
    p.zeta_t = if fig == "6a" { 0.0 } else { 0.01 };
    let mut b = MapBase::new(p);
    if fig == "8" {
        b.params.friction.law = FrictionLaw::Cubic {
            mu_o: 0.5,
            mu_m: 0.5 / 1.5,
            v_m: 1.0,
        };
        b.family = LawFamily::Cubic {
            v_m: 1.0,
            mu_m: MuM::Ratio(1.5),
        };
    }
    b
}

fn no_decision() -> TorsionOptions {
    TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    }
}

/// The Hopf-unstable cells of a figure's `n x n` grid (Omega 0.5..4, mu_o 0..1), every
/// `stride`-th.
fn hopf_cells(fig: &str, n: usize, stride: usize) -> Vec<(f64, f64)> {
    let b = base(fig);
    let (om, mu) = (
        GridAxis::new(0.5, 4.0, n).unwrap(),
        GridAxis::new(0.0, 1.0, n).unwrap(),
    );
    let mut out = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (w, m) = (om.value(i), mu.value(j));
            if torsion_cell(&b, w, m, &no_decision()).unwrap().region == TorsionRegion::Hopf {
                out.push((w, m));
            }
        }
    }
    out.into_iter().step_by(stride).collect()
}

/// Cells of the three figures (Hopf-unstable, one unstable pair) at which the manifold is
/// checked: slow and fast growth, small and large `mu_o`.
const CELLS: [(&str, f64, f64); 4] = [
    ("6b", 3.257576, 0.030303),
    ("6b", 1.808081, 0.212121),
    ("6a", 2.0, 0.5),
    ("8", 2.5, 0.2),
];

fn manifold(fig: &str, w: f64, m: f64) -> (Params, UnstableManifold) {
    let b = base(fig);
    let c = torsion_cell(&b, w, m, &no_decision()).unwrap();
    assert_eq!(c.region, TorsionRegion::Hopf, "{fig} {w} {m}");
    let r = c.primary_root().unwrap();
    let p = b.at(w, m);
    let um = UnstableManifold::new(&p, &r.whirl, &r.eig).expect("one unstable pair");
    (p, um)
}

fn max_defect(um: &UnstableManifold, amplitude: f64) -> f64 {
    (0..8)
        .map(|k| {
            um.defect(Complex::from_polar(
                0.5 * amplitude,
                0.25 * std::f64::consts::PI * k as f64,
            ))
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_defect_is_fourth_order_in_the_amplitude() {
    // W and the reduced dynamics are exact to third order, so the defect
    // F(W(z)) - DW(z) z' is O(|z|^4): halving the amplitude divides it by 16 (by 8 or 4
    // if a third- or second-order coefficient were wrong; the fifth-order terms move the
    // ratio by O(amplitude), some percent at 0.02).
    for (fig, w, m) in CELLS {
        let (_, um) = manifold(fig, w, m);
        for a in [0.02, 0.01] {
            let ratio = max_defect(&um, a) / max_defect(&um, 0.5 * a);
            println!("{fig} {w} {m}: amplitude {a}: ratio {ratio:.2}");
            assert!(
                (14.0..=18.0).contains(&ratio),
                "{fig} {w} {m}: amplitude {a}: ratio {ratio}"
            );
        }
    }
}

/// The reduced dynamics `z' = lambda z + g21 z |z|^2` as a real 2-D system.
struct Reduced<'a>(&'a UnstableManifold);

impl jeffcott::ode::OdeSystem for Reduced<'_> {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let zd = self.0.z_dot(Complex::new(y[0], y[1]));
        dy[0] = zd.re;
        dy[1] = zd.im;
    }
}

#[test]
fn the_reduced_flow_in_closed_form_solves_its_equation() {
    // z(t) of the closed form against the reduced dynamics integrated by DOP853, and
    // time_to against flow.
    for (fig, w, m) in CELLS {
        let (_, um) = manifold(fig, w, m);
        let c = um.coordinate(&[1e-4, 1e-4, 0.0, 0.0]);
        let t = um.time_to(c, 0.03).expect("reaches 0.03");
        let z = um.flow(c, t).unwrap();
        assert!((z.norm() - 0.03).abs() < 1e-12, "{fig}: {}", z.norm());
        let opts = Options {
            rtol: 1e-12,
            atol: 1e-16,
            max_steps: 10_000_000,
            ..Options::default()
        };
        let sys = Reduced(&um);
        let sol = integrate(
            &mut Dop853::new(),
            &sys,
            0.0,
            &[c.re, c.im],
            t,
            &opts,
            &OutputTimes::None,
            &[],
        )
        .unwrap();
        let err = (Complex::new(sol.y_final[0], sol.y_final[1]) - z).norm();
        println!(
            "{fig} {w} {m}: t = {t:.1}, |z| = {:.4}, g21 = {}, closed form against DOP853 {err:.2e}",
            z.norm(),
            um.g21()
        );
        // The phase im t (hundreds of radians) carried at rtol 1e-12.
        assert!(
            err < 1e-9 * z.norm() * (1.0 + um.lambda().im * t),
            "{fig}: {err}"
        );
    }
}

#[test]
fn the_closed_form_growth_is_the_integrated_growth() {
    // The perturbed equilibrium integrated (DOP853, rtol 1e-12) up to the start's time
    // reaches the start's state to within 0.1 % of its amplitude, and at least three times
    // closer than the first-order (eigenvector) part alone: the growth rate, the phase and
    // both orders of the manifold are checked against the flow itself.
    for (fig, w, m) in CELLS {
        let (p, um) = manifold(fig, w, m);
        let d = [1e-4, 1e-4, 0.0, 0.0];
        let s = um.start(&d, 1e-4).expect("a start");
        let model = RigidContactModel::new(p).unwrap();
        let sys = Regularised::new(&model);
        let mut y0 = um.state(0.0, Complex::new(0.0, 0.0));
        for k in 0..4 {
            y0[k] += d[k];
        }
        let opts = Options {
            rtol: 1e-12,
            atol: 1e-14,
            max_steps: 10_000_000,
            ..Options::default()
        };
        let sol = integrate(
            &mut Dop853::new(),
            &sys,
            0.0,
            &y0,
            s.t,
            &opts,
            &OutputTimes::None,
            &[],
        )
        .unwrap();
        let dist = (0..4)
            .map(|k| (sol.y_final[k] - s.y[k]).abs())
            .fold(0.0, f64::max);
        let z = um.flow(um.coordinate(&d), s.t).unwrap();
        let first: Vec<f64> = (0..4).map(|k| 2.0 * (z * um.eigenvector()[k]).re).collect();
        let eq = um.state(s.t, Complex::new(0.0, 0.0));
        let dist_first = (0..4)
            .map(|k| (sol.y_final[k] - eq[k] - first[k]).abs())
            .fold(0.0, f64::max);
        println!(
            "{fig} {w} {m}: amplitude {} at t = {:.1} ({:.2} growth lengths), distance {dist:.2e}, first order alone {dist_first:.2e}",
            s.amplitude, s.t, s.t * um.lambda().re
        );
        assert!(dist <= 1e-3 * s.amplitude, "{fig} {w} {m}: {dist}");
        assert!(
            dist_first >= 3.0 * dist,
            "{fig} {w} {m}: {dist_first} against {dist}"
        );
    }
}

#[test]
fn the_decision_is_the_same_from_either_start() {
    // Every 40th Hopf-unstable cell of the three figures at 100 x 100: the same outcome
    // with the growth in closed form as integrated from the perturbed equilibrium in at
    // least 99.5 % of them (the standard for two methods; the whole maps: docs/maps.md
    // "The growth in closed form", where every differing cell also changes with the
    // perturbation or the tolerance), and the same lift-off time (median difference
    // below 1e-3 time units over the lift-off cells: a start off in growth or phase would
    // shift every one).
    let literal = CycleSettings {
        manifold_start: false,
        ..CycleSettings::default()
    };
    let (mut same, mut all, mut dt) = (0usize, 0usize, Vec::new());
    for fig in ["6a", "6b", "8"] {
        let b = base(fig);
        for (w, m) in hopf_cells(fig, 100, 40) {
            let c = torsion_cell(&b, w, m, &no_decision()).unwrap();
            let r = c.primary_root().unwrap();
            let p = b.at(w, m);
            let a = hopf_outcome(&p, &r.whirl, &r.eig, &CycleSettings::default()).unwrap();
            let l = hopf_outcome(&p, &r.whirl, &r.eig, &literal).unwrap();
            all += 1;
            if a.outcome == l.outcome {
                same += 1;
                if a.outcome == CycleOutcome::LiftOff {
                    dt.push((a.t_end - l.t_end).abs());
                }
            } else {
                println!(
                    "differs: {fig} Omega {w} mu_o {m}: {:?} at {} against {:?} at {}",
                    a.outcome, a.t_end, l.outcome, l.t_end
                );
            }
        }
    }
    dt.sort_by(f64::total_cmp);
    let median = dt[dt.len() / 2];
    println!(
        "{same} of {all} the same; lift-off times: median difference {median:.2e}, {} cells",
        dt.len()
    );
    assert!(same as f64 >= 0.995 * all as f64, "{same} of {all}");
    assert!(median < 1e-3, "{median}");
}

#[test]
fn a_growth_that_outlasts_the_cap_is_the_caps_outcome() {
    // Fig. 6(a) cells at small mu_o with Re(lambda) about 1.3e-4 and 1.7e-4: the closed-form
    // growth reaches the start's amplitude only after the cap (2e4), so only the last chunk
    // is integrated. The outcome is the literal integration's (a cycle at the cap, not
    // converged), and the cap's F_n minimum and amplitude (over that last chunk) agree with
    // it to the closed form's accuracy at that amplitude (relative 1e-4 asserted, 2e-6 to
    // 7e-6 measured; the amplitude is below 0.002 there), with a hundredth of the steps.
    let literal = CycleSettings {
        manifold_start: false,
        ..CycleSettings::default()
    };
    let b = base("6a");
    for (w, m) in [(1.0964, 0.0426), (1.0350, 0.0501)] {
        let c = torsion_cell(&b, w, m, &no_decision()).unwrap();
        assert_eq!(c.region, TorsionRegion::Hopf, "{w} {m}");
        let r = c.primary_root().unwrap();
        let p = b.at(w, m);
        let s = CycleSettings::default();
        let t_cap = s.t_cap(r.eig.max_re());
        let um = UnstableManifold::new(&p, &r.whirl, &r.eig).unwrap();
        let start = um.start(&[1e-4, 1e-4, 0.0, 0.0], 1e-4).unwrap();
        assert!(
            start.t > t_cap,
            "{w} {m}: start at {} before the cap {t_cap}",
            start.t
        );
        let a = hopf_outcome(&p, &r.whirl, &r.eig, &s).unwrap();
        let l = hopf_outcome(&p, &r.whirl, &r.eig, &literal).unwrap();
        println!("{w} {m}: {a:?}\n  literal {l:?}");
        assert_eq!(
            (a.outcome, a.converged, a.t_end),
            (CycleOutcome::Cycle, false, t_cap)
        );
        assert_eq!(
            (l.outcome, l.converged, l.t_end),
            (a.outcome, a.converged, a.t_end)
        );
        assert!((a.f_n_min - l.f_n_min).abs() <= 1e-4 * l.f_n_min, "{w} {m}");
        assert!(
            (a.amplitude - l.amplitude).abs() <= 1e-4 * l.amplitude,
            "{w} {m}"
        );
        assert!(
            a.steps * 100 < l.steps,
            "{w} {m}: {} against {}",
            a.steps,
            l.steps
        );
    }
}
