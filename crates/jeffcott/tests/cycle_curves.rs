//! Two-parameter curves of cycle bifurcations (issue 12): grazing and period doubling in
//! `(Omega, mu_o)`, checked against the one-parameter cycle branches they are made of.

use jeffcott::continuation::arclength::Settings;
use jeffcott::continuation::codim2::cycles::{find_cycle_start, run_cycle_curve, CycleCurveKind};
use jeffcott::continuation::codim2::ParamBox;
use jeffcott::{FrictionLaw, Params};

fn params(zeta_t: f64, mu_o: f64) -> Params {
    let mut p = Params {
        zeta_t,
        ..Params::default()
    };
    p.friction.law = FrictionLaw::Coulomb { mu_o };
    p
}

fn settings() -> Settings {
    Settings {
        ds: 0.02,
        ds_max: 0.1,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        max_points: 400,
        ..Settings::default()
    }
}

/// The one-parameter branch's special point of `kind` at `mu_o`, nearest `omega`.
fn branch_point(zeta_t: f64, kind: CycleCurveKind, omega: f64, mu_o: f64, b: &ParamBox) -> f64 {
    find_cycle_start(params(zeta_t, mu_o), kind, (omega, mu_o), b, &settings())
        .unwrap()
        .1
}

/// Every point of the grazing curve through Fig. 7(a)'s GR (`zeta_t = 0`, `mu_o = 0.35`,
/// the issue's `Omega` near 1.4257) is the GR of the one-parameter cycle branch at its
/// `mu_o`, re-solved from the Hopf point there. Both are zeros of the same `min F_n` to
/// Newton's 1e-9 and the branch's GR is located to 1e-9 in arclength; `dOmega/dmu_o` along
/// the curve is below 1, so 1e-6 in `Omega` leaves a margin of 100 over both.
#[test]
fn grazing_curve_points_are_the_branch_grazing_points() {
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.3, 0.4),
    };
    let c = run_cycle_curve(
        params(0.0, 0.35),
        CycleCurveKind::Grazing,
        (1.4257, 0.35),
        b,
        &settings(),
    )
    .unwrap();
    assert!((c.start.0 - 1.4257).abs() < 5e-5, "start {:?}", c.start);
    assert!(c.points.len() >= 5, "{} points", c.points.len());
    // Both halves end on the mu_o edges of the box, located there to 1e-9.
    let (first, last) = (&c.points[0], c.points.last().unwrap());
    assert_eq!((first.label.as_str(), last.label.as_str()), ("EP", "EP"));
    let edges = [first.mu_o.min(last.mu_o), first.mu_o.max(last.mu_o)];
    assert!(
        (edges[0] - 0.3).abs() < 1e-8 && (edges[1] - 0.4).abs() < 1e-8,
        "{edges:?}"
    );
    for q in &c.points {
        assert!(
            q.condition.abs() < 1e-9,
            "min F_n {} at {}",
            q.condition,
            q.omega
        );
        let w = branch_point(0.0, CycleCurveKind::Grazing, q.omega, q.mu_o, &b);
        assert!(
            (w - q.omega).abs() < 1e-6,
            "mu_o = {}: curve {} vs branch GR {w}",
            q.mu_o,
            q.omega
        );
    }
}

/// Every point of the period-doubling curve through Fig. 7(b)'s PD (`zeta_t = 0.01`,
/// `mu_o = 0.1`, the issue's `Omega` near 2.2087) is the PD of the one-parameter cycle
/// branch at its `mu_o`, re-solved from the Hopf point there (the branch's PD test is the
/// product of `1 + mu_i` over the multipliers, located to 1e-9 in arclength; the curve's
/// condition is `det(M + I)` on the augmented system, solved to Newton's 1e-9). The
/// comparison is at the curve point's own `mu_o`, so the curve's slope does not enter:
/// 1e-6 in `Omega` is a margin of 1000 over both. The curve turns in `Omega` near
/// `mu_o = 0.12`, where the branch has two PD points; the nearest is compared.
#[test]
fn pd_curve_points_are_the_branch_period_doublings() {
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.05, 0.15),
    };
    let c = run_cycle_curve(
        params(0.01, 0.1),
        CycleCurveKind::PeriodDoubling,
        (2.2087, 0.1),
        b,
        &settings(),
    )
    .unwrap();
    assert!((c.start.0 - 2.2087).abs() < 5e-5, "start {:?}", c.start);
    let (first, last) = (&c.points[0], c.points.last().unwrap());
    assert_eq!((first.label.as_str(), last.label.as_str()), ("EP", "EP"));
    let edges = [first.mu_o.min(last.mu_o), first.mu_o.max(last.mu_o)];
    assert!(
        (edges[0] - 0.05).abs() < 1e-8 && (edges[1] - 0.15).abs() < 1e-8,
        "{edges:?}"
    );
    // The curve is not a line of constant Omega: it turns (a minimum of Omega inside).
    let w_min = c
        .points
        .iter()
        .map(|q| q.omega)
        .fold(f64::INFINITY, f64::min);
    assert!(
        w_min < first.omega.min(last.omega) - 1e-2,
        "no turn: {w_min}"
    );
    for q in &c.points {
        assert!(
            q.condition.abs() < 1e-9,
            "det(M + I) {} at {}",
            q.condition,
            q.omega
        );
        let w = branch_point(0.01, CycleCurveKind::PeriodDoubling, q.omega, q.mu_o, &b);
        assert!(
            (w - q.omega).abs() < 1e-6,
            "mu_o = {}: curve {} vs branch PD {w}",
            q.mu_o,
            q.omega
        );
    }
}

/// The Neimark-Sacker curve through the NS of Fig. 7(b)'s doubled orbit (`zeta_t = 0.01`,
/// `mu_o = 0.1`: the orbit born at the PD near `Omega = 2.2087` loses stability to a torus):
/// every point is the NS of the one-parameter doubled branch at its `mu_o`, re-solved from
/// the Hopf point through the PD there (the branch's NS test is the bialternate product of
/// the multipliers, located to 1e-9 in arclength; the curve's condition `det(C2(M) - I)`
/// solved to Newton's 1e-9; compared at the point's own `mu_o`: margin 1000). At each
/// point a complex pair sits on the unit circle to 1e-6 (the condition's zero is that
/// pair, not a neutral saddle).
#[test]
fn ns_curve_points_are_the_doubled_branch_torus_points() {
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.097, 0.103),
    };
    let c = run_cycle_curve(
        params(0.01, 0.1),
        CycleCurveKind::NeimarkSacker,
        (2.7278, 0.1),
        b,
        &settings(),
    )
    .unwrap();
    assert!((c.start.0 - 2.7278).abs() < 5e-5, "start {:?}", c.start);
    let (first, last) = (&c.points[0], c.points.last().unwrap());
    assert_eq!((first.label.as_str(), last.label.as_str()), ("EP", "EP"));
    assert!(c.points.len() >= 3, "{} points", c.points.len());
    for q in &c.points {
        assert!(
            q.condition.abs() < 1e-9,
            "det(C2(M) - I) {} at {}",
            q.condition,
            q.omega
        );
        let w = branch_point(0.01, CycleCurveKind::NeimarkSacker, q.omega, q.mu_o, &b);
        assert!(
            (w - q.omega).abs() < 1e-6,
            "mu_o = {}: curve {} vs branch NS {w}",
            q.mu_o,
            q.omega
        );
        let mut p = params(0.01, q.mu_o);
        p.omega = q.omega;
        let sys = jeffcott::continuation::periodic::RigidCycles {
            base: p,
            param: jeffcott::continuation::periodic::CycleParam::Omega,
            opts: Default::default(),
        };
        let info = jeffcott::continuation::periodic::cycle_info(&sys, &q.u, q.omega).unwrap();
        let on_circle = info
            .floquet
            .nontrivial()
            .iter()
            .filter(|m| m.1.abs() > 1e-3)
            .map(|m| (m.0.hypot(m.1) - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            on_circle < 1e-6,
            "complex pair off the circle by {on_circle}"
        );
    }
}

/// Over the whole box the NS curve of Fig. 7(b)'s doubled orbit closes on itself (the
/// engine's closure test), and all along the loop the zero of `det(C2(M) - I)` is a complex
/// pair on the unit circle (to 1e-6: Newton's 1e-9 on the condition, whose derivative in
/// `|mu|` is of order one), not a neutral saddle.
#[test]
fn ns_curve_of_the_doubled_orbit_is_a_closed_loop_of_torus_points() {
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    };
    let c = run_cycle_curve(
        params(0.01, 0.1),
        CycleCurveKind::NeimarkSacker,
        (2.7278, 0.1),
        b,
        &settings(),
    )
    .unwrap();
    assert!(c.closed, "ends {:?}", c.ends);
    // No codim-2 point on the loop (docs/cycle-curves.md says so).
    assert!(c.specials.is_empty(), "{:?}", c.specials);
    for q in &c.points {
        let mut p = params(0.01, q.mu_o);
        p.omega = q.omega;
        let sys = jeffcott::continuation::periodic::RigidCycles {
            base: p,
            param: jeffcott::continuation::periodic::CycleParam::Omega,
            opts: Default::default(),
        };
        let info = jeffcott::continuation::periodic::cycle_info(&sys, &q.u, q.omega).unwrap();
        let on_circle = info
            .floquet
            .nontrivial()
            .iter()
            .filter(|m| m.1.abs() > 1e-3)
            .map(|m| (m.0.hypot(m.1) - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            on_circle < 1e-6,
            "({}, {}): complex pair off the circle by {on_circle}",
            q.omega,
            q.mu_o
        );
    }
}

/// The grazing curve of Fig. 7(a)'s cycles continued down from `mu_o = 0.4` crosses a kink
/// (issue 12): near `(Omega, mu_o) = (1.32, 0.033)` the critical orbit's segment sequence
/// changes (one mode switch per period on the steep side, none on the flat side: the
/// slip reversal of the grazing orbit disappears), the engine's step halving stalls there
/// and the curve is restarted past it. Points on both sides of the kink are the GR of the
/// one-parameter branch re-solved independently at their `mu_o` (to 1e-6 in `Omega`, as
/// above: both zeros of the same `min F_n` to 1e-9; on the flat side `dOmega/dmu_o` is
/// about 15, so the curve's 1e-9 residual in `mu_o` is still far below 1e-6 in `Omega`).
/// Past the kink the curve ends (`LO`) on the whirl's lift-off line, `Omega = 0.833712` for
/// every `mu_o` (the oracle), to 1e-4 (the tolerance of the touch test).
#[test]
fn grazing_curve_crosses_the_kink_and_ends_on_lift_off() {
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 0.4),
    };
    let c = run_cycle_curve(
        params(0.0, 0.35),
        CycleCurveKind::Grazing,
        (1.4257, 0.35),
        b,
        &settings(),
    )
    .unwrap();
    assert!(!c.kinks.is_empty(), "no kink crossed: ends {:?}", c.ends);
    let k = &c.kinks[0];
    assert_ne!(k.switches.0, k.switches.1, "kink {k:?}");
    let ends: Vec<&str> = [&c.points[0], c.points.last().unwrap()]
        .iter()
        .map(|q| q.label.as_str())
        .collect();
    let lo = [&c.points[0], c.points.last().unwrap()]
        .into_iter()
        .find(|q| q.label == "LO")
        .unwrap_or_else(|| panic!("no LO end: {ends:?}, {:?}", c.ends));
    assert!((lo.omega - 0.833712).abs() < 1e-4, "LO at {}", lo.omega);
    // Points on each side of the kink where the branch at their mu_o meets the curve once:
    // on the steep side at mu_o 0.27 to 0.34 (at 0.2 and below, the branch in Omega from the nearest
    // Hopf point inside the box is another family: no GR on it), on the
    // flat side at Omega below 1.15 (the steep side is at Omega above 1.32 there).
    let pick = |f: &dyn Fn(f64, f64) -> bool| {
        let all: Vec<usize> = (0..c.points.len())
            .filter(|&j| f(c.points[j].omega, c.points[j].mu_o))
            .collect();
        all.into_iter().take(3).collect::<Vec<_>>()
    };
    let mut picks = pick(&|_, m| m > 0.27 && m < 0.34);
    let n_steep = picks.len();
    picks.extend(pick(&|w, m| w > 0.9 && w < 1.15 && m < 0.06));
    assert!(
        n_steep >= 1 && picks.len() >= n_steep + 2,
        "picks {picks:?}"
    );
    for j in picks {
        let q = &c.points[j];
        assert!(
            q.condition.abs() < 1e-9,
            "min F_n {} at {}",
            q.condition,
            q.omega
        );
        let w = branch_point(0.0, CycleCurveKind::Grazing, q.omega, q.mu_o, &b);
        assert!(
            (w - q.omega).abs() < 1e-6,
            "point {j}, mu_o = {}: curve {} vs branch GR {w}",
            q.mu_o,
            q.omega
        );
    }
}

/// The grazing curve's Jacobian (monodromy, `grad F_n Phi(t*)` at the interior minimum,
/// four orbits for the `Omega` and `mu_o` columns) equals central differences of the
/// whole residual (every unknown, steps `eps^(1/3) max(|x|, 1)`) at Fig. 7(a)'s GR.
/// The differences carry the orbit integration's error (`rtol 1e-11`) divided by the step
/// (`6e-6`): about `2e-6` relative; truncation `h^2 ~ 4e-11`. `1e-4` of each row's
/// largest entry leaves a margin of 50.
#[test]
fn grazing_jacobian_equals_central_differences() {
    use jeffcott::continuation::codim2::cycles::CycleCurveProblem;
    use jeffcott::continuation::problem::central_jacobian;
    use jeffcott::continuation::ContinuationProblem;
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.3, 0.4),
    };
    let pa = params(0.0, 0.35);
    let (u, w) =
        find_cycle_start(pa, CycleCurveKind::Grazing, (1.4257, 0.35), &b, &settings()).unwrap();
    let prob = CycleCurveProblem::new(pa, CycleCurveKind::Grazing);
    let (mut ja, mut pa_) = (vec![0.0; 36], vec![0.0; 6]);
    prob.jacobian(&u, w, &mut ja, &mut pa_).unwrap();
    let (mut jf, mut pf) = (vec![0.0; 36], vec![0.0; 6]);
    central_jacobian(&prob, &u, w, &mut jf, &mut pf).unwrap();
    for i in 0..6 {
        let row_a: Vec<f64> = (0..6).map(|j| ja[i * 6 + j]).chain([pa_[i]]).collect();
        let row_f: Vec<f64> = (0..6).map(|j| jf[i * 6 + j]).chain([pf[i]]).collect();
        let scale = row_f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..7 {
            assert!(
                (row_a[j] - row_f[j]).abs() <= 1e-4 * scale,
                "row {i} col {j}: {} vs {} (scale {scale})",
                row_a[j],
                row_f[j]
            );
        }
    }
}

/// Closure across a kink: the engine tests closure against its piece's first point only,
/// so the curve's halves test the points of later pieces against the half's start
/// (`returns_to_start`). On a circle of 12 equal steps in `(Omega, mu_o)` (a kink after
/// point 5) the return is point 12; the same points heading the other way are no return.
#[test]
fn a_curve_returning_to_its_start_after_a_kink_is_closed() {
    use jeffcott::continuation::arclength::Point;
    use jeffcott::continuation::codim2::cycles::returns_to_start;
    let (r, n) = (0.1, 12);
    let ds = r * std::f64::consts::TAU / n as f64;
    let circle = |sign: f64| -> Vec<Point> {
        (0..=n + 2)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / n as f64;
                let mut tangent = vec![0.0; 7];
                tangent[6] = -a.sin() * sign;
                tangent[5] = a.cos() * sign;
                Point {
                    u: vec![0.0, 0.0, 0.0, 0.0, 2.0, 0.5 + r * a.sin()],
                    p: 1.5 + r * a.cos(),
                    tangent,
                    tests: vec![],
                    ds: if k == 0 { 0.0 } else { ds },
                    newton_iterations: 3,
                }
            })
            .collect()
    };
    assert_eq!(returns_to_start(&circle(1.0), 6), Some(n));
    let mut back = circle(1.0);
    back[1..]
        .iter_mut()
        .for_each(|q| q.tangent.iter_mut().for_each(|v| *v = -*v));
    assert_eq!(returns_to_start(&back, 6), None);
}

/// The full-box grazing curve of Fig. 7(a)'s cycles past its former upper end
/// `(1.7221, 0.6467)`: there the slip reversal's end reaches the shooting's section
/// `gamma' = Omega` (the phase condition folds; the orbit does not), the start moves along
/// the orbit (a kink `section`) and the curve goes on to higher `mu_o`, to a double grazing:
/// its last orbit, sampled at 800 times independently of the event location, has two
/// separated local minima of `F_n` both below `1e-4` (sampling at `T/800 = 2.5e-3` misses a
/// zero minimum by `F_n'' dt^2 / 8`, below `1e-5` for `F_n'' < 10`). The other end is `LO`.
#[test]
fn full_box_grazing_curve_passes_the_section_fold_to_a_double_grazing() {
    use jeffcott::continuation::codim2::cycles::CycleCurveProblem;
    use jeffcott::continuation::periodic::field::RigidField;
    use jeffcott::continuation::periodic::integrate_orbit;
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    };
    let c = run_cycle_curve(
        params(0.0, 0.35),
        CycleCurveKind::Grazing,
        (1.4257, 0.35),
        b,
        &settings(),
    )
    .unwrap();
    let k = c
        .kinks
        .iter()
        .find(|k| k.stepped == "section")
        .unwrap_or_else(|| panic!("no section kink: {:?}", c.kinks));
    let q = &c.points[k.index];
    // The start moves where |v_rel(z0)| falls below 1e-3 (1 + Omega R/delta), a little
    // before the fold of the phase condition at (1.7221, 0.6467).
    assert!(
        (q.omega - 1.7221).abs() < 5e-3 && (q.mu_o - 0.6467).abs() < 5e-3,
        "{q:?}"
    );
    assert!(c.points.iter().any(|q| q.mu_o > 0.7), "ends {:?}", c.ends);
    let labels = [
        c.points[0].label.as_str(),
        c.points.last().unwrap().label.as_str(),
    ];
    assert!(labels.contains(&"LO"), "{labels:?}");
    let (end, why) = if c.points[0].label == "LO" {
        (c.points.last().unwrap(), &c.ends[1])
    } else {
        (&c.points[0], &c.ends[0])
    };
    assert!(why.contains("double grazing"), "{why}");
    let prob = CycleCurveProblem::new(params(0.0, end.mu_o), CycleCurveKind::Grazing);
    let sys = prob.at_mu(end.mu_o).unwrap();
    let field: RigidField = sys.field(end.omega).unwrap();
    let z0 = [end.u[0], end.u[1], end.u[2], end.u[3]];
    let t = end.u[4];
    let n = 800;
    let f: Vec<f64> = (1..n)
        .map(|i| {
            let o =
                integrate_orbit(&field, &z0, t * i as f64 / n as f64, false, &sys.opts).unwrap();
            field.value(o.mode_end, &o.z).1
        })
        .collect();
    let minima: Vec<usize> = (1..f.len() - 1)
        .filter(|&i| f[i] < f[i - 1] && f[i] <= f[i + 1] && f[i] < 1e-4)
        .collect();
    assert!(
        minima.len() >= 2 && minima[minima.len() - 1] - minima[0] > n / 10,
        "minima {:?}",
        minima.iter().map(|&i| (i, f[i])).collect::<Vec<_>>()
    );
}

/// Jacobi's formula for the `PD` and `NS` conditions' derivatives in `M`
/// (`multiplier_condition_derivative`) against central differences of the conditions
/// themselves along `M + e dM` for a generic `M` and `dM`: both conditions are
/// polynomials of degree 4 and 12 in `e`, so the difference's truncation is
/// `e^2 |g'''| / 6 ~ 1e-12` at `e = 1e-6`, its rounding `1e-16 / 1e-6 = 1e-10` (relative).
#[test]
fn condition_derivatives_equal_differences_of_the_conditions() {
    use jeffcott::continuation::codim2::cycles::{
        multiplier_condition, multiplier_condition_derivative,
    };
    use nalgebra::Matrix4;
    let m = Matrix4::from_fn(|i, j| {
        ((3 * i + 7 * j + 1) as f64 * 0.37).sin() + if i == j { 0.4 } else { 0.0 }
    });
    let dm = Matrix4::from_fn(|i, j| ((5 * i + 2 * j + 3) as f64 * 0.91).cos());
    for kind in [
        CycleCurveKind::PeriodDoubling,
        CycleCurveKind::NeimarkSacker,
        CycleCurveKind::Fold,
    ] {
        let e = 1e-6;
        let fd = (multiplier_condition(kind, &(m + dm * e))
            - multiplier_condition(kind, &(m - dm * e)))
            / (2.0 * e);
        let d = multiplier_condition_derivative(kind, &m, &dm);
        assert!(
            (d - fd).abs() <= 1e-8 * fd.abs().max(1.0),
            "{kind:?}: {d} vs {fd}"
        );
    }
}

/// The `PD`, `NS` and `LPC` curves' Jacobians (the monodromy's rows, `g'(M)[dM]` with `dM/dT = J M`
/// exact and forward differences of `M` in the other unknowns) equal central differences of
/// the whole residual at their starts (Fig. 7(b)'s PD, the doubled orbit's NS, Fig. 6(b)'s
/// fold of cycles at `mu_o = 0.216`). Forward
/// differences at `1e-5` carry a truncation of about `1e-5` relative and the orbit's error
/// (`rtol 1e-11`) over the step, `1e-6`; the reference's central differences `2e-6`. `1e-3`
/// of each row's largest entry leaves a margin of 50 over both.
#[test]
fn multiplier_jacobians_equal_central_differences() {
    use jeffcott::continuation::codim2::cycles::CycleCurveProblem;
    use jeffcott::continuation::problem::central_jacobian;
    use jeffcott::continuation::ContinuationProblem;
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.05, 0.15),
    };
    for (kind, w0, m0) in [
        (CycleCurveKind::PeriodDoubling, 2.2087, 0.1),
        (CycleCurveKind::NeimarkSacker, 2.7278, 0.1),
        (CycleCurveKind::Fold, 3.82, 0.216),
    ] {
        let pb = params(0.01, m0);
        let b = ParamBox {
            mu_o: (m0 - 0.05, m0 + 0.05),
            ..b
        };
        let (u, w) = find_cycle_start(pb, kind, (w0, m0), &b, &settings()).unwrap();
        let prob = CycleCurveProblem::new(pb, kind);
        let (mut ja, mut pa_) = (vec![0.0; 36], vec![0.0; 6]);
        prob.jacobian(&u, w, &mut ja, &mut pa_).unwrap();
        let (mut jf, mut pf) = (vec![0.0; 36], vec![0.0; 6]);
        central_jacobian(&prob, &u, w, &mut jf, &mut pf).unwrap();
        for i in 0..6 {
            let row_a: Vec<f64> = (0..6).map(|j| ja[i * 6 + j]).chain([pa_[i]]).collect();
            let row_f: Vec<f64> = (0..6).map(|j| jf[i * 6 + j]).chain([pf[i]]).collect();
            let scale = row_f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for j in 0..7 {
                assert!(
                    (row_a[j] - row_f[j]).abs() <= 1e-3 * scale,
                    "{kind:?} row {i} col {j}: {} vs {} (scale {scale})",
                    row_a[j],
                    row_f[j]
                );
            }
        }
    }
}

/// Fig. 6(b)'s grazing curve (`zeta_t = 0.01`, from the cycles born at the Hopf point
/// `Omega = 2.0653`, `mu_o = 0.1`; the box of the figure) crosses the corner near
/// `(Omega, mu_o) = (2.93434, 0.17336)` where the grazing orbit's short stick segment
/// vanishes (two mode switches per period on one side, none on the other): it stops
/// ahead of the corner (the stick segment at `2e-3 T`) and jumps it, so at most 6 of its
/// points lie within `2e-3` of the corner (before: 161 points of steps down to `1e-7`), and
/// it goes on to the box's `Omega = 4` edge at both ends. Every point near the corner
/// grazes: its orbit, sampled independently of the event location (800 times over the
/// period, then 500 times at `T/200000` around the smallest sample), has a smallest `F_n`
/// within `[-1e-9, 1e-6]`, and the event-located minimum is 0 to Newton's 1e-9.
#[test]
fn fig6b_grazing_curve_jumps_the_stick_corner_in_a_few_points() {
    use jeffcott::continuation::codim2::cycles::CycleCurveProblem;
    use jeffcott::continuation::periodic::field::RigidField;
    use jeffcott::continuation::periodic::integrate_orbit;
    let b = ParamBox {
        omega: (0.5, 4.0),
        mu_o: (0.0, 1.0),
    };
    let p = params(0.01, 0.1).with_sign(jeffcott::SignModel::Exact);
    let c = run_cycle_curve(p, CycleCurveKind::Grazing, (2.0653, 0.1), b, &settings()).unwrap();
    let near: Vec<usize> = (0..c.points.len())
        .filter(|&i| {
            (c.points[i].omega - 2.93434).abs() < 2e-3 && (c.points[i].mu_o - 0.17336).abs() < 2e-3
        })
        .collect();
    assert!(
        !near.is_empty() && near.len() <= 6,
        "{} points near the corner",
        near.len()
    );
    let k = c
        .kinks
        .iter()
        .find(|k| near.contains(&k.index) || near.contains(&(k.index + 1)))
        .unwrap_or_else(|| panic!("no kink at the corner: {:?}", c.kinks));
    assert_ne!(k.switches.0, k.switches.1, "{k:?}");
    for q in [&c.points[0], c.points.last().unwrap()] {
        assert!(
            q.label == "EP" && (q.omega - 4.0).abs() < 1e-8,
            "end {q:?}, ends {:?}",
            c.ends
        );
    }
    for &i in &near {
        let q = &c.points[i];
        assert!(
            q.condition.abs() < 1e-9,
            "point {i}: min F_n {}",
            q.condition
        );
        let prob = CycleCurveProblem::new(p, CycleCurveKind::Grazing);
        let sys = prob.at_mu(q.mu_o).unwrap();
        let field: RigidField = sys.field(q.omega).unwrap();
        let z0 = [q.u[0], q.u[1], q.u[2], q.u[3]];
        let f_at = |t: f64| {
            let o = integrate_orbit(&field, &z0, t, false, &sys.opts).unwrap();
            field.value(o.mode_end, &o.z).1
        };
        // Over the whole orbit (T/800) nothing below 0; near its smallest sample, at
        // steps T/200000 (a zero minimum missed by F_n'' dt^2 / 8 < 1e-7 for F_n'' < 1e4).
        let n = 800;
        let (j_min, f_coarse) = (1..n)
            .map(|j| (j, f_at(q.u[4] * j as f64 / n as f64)))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let t0 = q.u[4] * j_min as f64 / n as f64;
        let dt = q.u[4] / n as f64;
        let f_fine = (-250..=250)
            .map(|j| f_at(t0 + dt * j as f64 / 250.0))
            .fold(f64::INFINITY, f64::min);
        assert!(
            f_coarse > -1e-9 && (-1e-9..1e-6).contains(&f_fine),
            "point {i} ({}, {}): sampled min F_n {f_coarse}, near it {f_fine}",
            q.omega,
            q.mu_o
        );
    }
}

/// The `PD` and `NS` curves are corrected by Broyden's method (from the Jacobian at the
/// previous point, Newton where it fails: `CycleCurveProblem::prefers_quasi_newton`), not
/// by Newton at every iteration. Each point of both curves over the Fig. 6 box (the `PD`
/// curve edge to edge, the `NS` loop), re-solved by full Newton at its `Omega`
/// (`newton_fixed_p` on the same defining system, Jacobian at every iteration, steps
/// below `1e-11 (1 + |u|)`), moves by less than the engine's step tolerance
/// `1e-9 (1 + |x|)` (max-norm): the quasi-Newton points are Newton's points.
#[test]
fn broyden_curve_points_are_newton_points() {
    use jeffcott::continuation::codim2::cycles::CycleCurveProblem;
    use jeffcott::continuation::periodic::shooting::newton_fixed_p;
    use jeffcott::continuation::ContinuationProblem;
    let b = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    };
    for (kind, from) in [
        (CycleCurveKind::PeriodDoubling, (2.2087, 0.1)),
        (CycleCurveKind::NeimarkSacker, (2.7278, 0.1)),
        (CycleCurveKind::Fold, (3.82, 0.216)),
    ] {
        let prob = CycleCurveProblem::new(params(0.01, from.1), kind);
        assert!(prob.prefers_quasi_newton());
        let c = run_cycle_curve(params(0.01, from.1), kind, from, b, &settings()).unwrap();
        assert!(c.points.len() >= 20, "{kind:?}: {} points", c.points.len());
        let mut worst = 0.0f64;
        // Not the LPC curve's GH end: its condition is O(amplitude^2) there, and Newton's
        // steps at 1e-11 do not settle (docs/cycle-curves.md, "Why the LPC curve stops").
        for q in c.points.iter().filter(|q| q.label != "GH") {
            let mut u = q.u.clone();
            u.push(q.mu_o);
            let Ok((v, _)) = newton_fixed_p(&prob, &u, q.omega, 1e-11, 8) else {
                panic!(
                    "{kind:?} ({}, {}) {}: Newton at 1e-11 fails",
                    q.omega, q.mu_o, q.label
                );
            };
            let scale = 1.0 + u.iter().fold(q.omega.abs(), |m, x| m.max(x.abs()));
            let moved = u
                .iter()
                .zip(&v)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            worst = worst.max(moved / scale);
            assert!(
                moved < 1e-9 * scale,
                "{kind:?} ({}, {}): Newton moves the point by {moved:e}",
                q.omega,
                q.mu_o
            );
        }
        eprintln!(
            "{kind:?}: {} points, largest move {worst:e} (1 + |x|)",
            c.points.len()
        );
    }
}

/// The box of Fig. 6(b).
fn fig6b_box() -> ParamBox {
    ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    }
}

/// The `gamma_hat` amplitude `|gamma''(0)| (T / 2 pi)^2` of a curve point's orbit.
fn amplitude(
    kind: CycleCurveKind,
    q: &jeffcott::continuation::codim2::cycles::CycleCurvePoint,
) -> f64 {
    use jeffcott::continuation::codim2::cycles::CycleCurveProblem;
    let prob = CycleCurveProblem::new(params(0.01, q.mu_o), kind);
    let sys = prob.at_mu(q.mu_o).unwrap();
    let o = sys.orbit(q.omega, &q.u[..4], q.u[4], false).unwrap();
    let (f, _, _) = sys.field(q.omega).unwrap().value(o.mode_start, &q.u[..4]);
    f[2].abs() * (q.u[4] / std::f64::consts::TAU).powi(2)
}

/// Fig. 6(b)'s fold-of-cycles curve (from the `LPC` of the cycles born at the Hopf point
/// near `Omega = 3.6` at `mu_o = 0.216`): each point is the fold of the one-parameter
/// cycle branch at its `mu_o` (located there as the zero of the tangent's `Omega`
/// component, not from the multipliers: two defining systems of one fold).
#[test]
fn lpc_curve_points_are_the_branch_folds() {
    let c = run_cycle_curve(
        params(0.01, 0.216),
        CycleCurveKind::Fold,
        (3.82, 0.216),
        fig6b_box(),
        &settings(),
    )
    .unwrap();
    let mut checked = 0;
    for q in c
        .points
        .iter()
        .step_by(6)
        .filter(|q| q.label.is_empty() && q.omega > 3.4)
    {
        let w = branch_point(0.01, CycleCurveKind::Fold, q.omega, q.mu_o, &fig6b_box());
        // Both hold their conditions to Newton's 1e-9, the branch's fold located to 1e-9
        // in arclength (they agree to 2e-10).
        assert!(
            (w - q.omega).abs() < 1e-8,
            "({}, {}): branch LPC {w}",
            q.omega,
            q.mu_o
        );
        checked += 1;
    }
    assert!(checked >= 4, "{checked}");
}

/// The angle between two directions (radians, either orientation), in `[0, pi/2]`.
fn angle(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::PI);
    d.min(std::f64::consts::PI - d)
}

/// Fig. 6(b)'s fold-of-cycles curve between two codim-2 points of other curves.
/// - It meets the period-doubling curve (from Fig. 7(b)'s PD) at a fold-flip point: the
///   `LPPD` of the `LPC` curve (zero of `det(M + I)` on `prod (mu - 1) = 0`) and of the `PD`
///   curve (zero of `prod (mu - 1)` on `det(M + I) = 0`) agree, and the two curves are
///   tangent there (the flip curve is a parabola tangent to the fold curve in the fold-flip
///   unfolding, as at a fold-Hopf point), within the angle each turns over its chord.
/// - It ends at the generalised Hopf point of the equilibria's Hopf curve (`l1 = 0`, an
///   independent computation): in the Bautin normal form the `LPC` curve reaches the `GH`
///   at a parameter distance proportional to the cycle's amplitude squared, so along the
///   curve `d / a^2` stays bounded as `a` falls (it would grow like `1 / a^2` if the curve
///   ended elsewhere), and the end (amplitude 0.03) lies within `2 a^2 = 1.8e-3` of the `GH`.
#[test]
fn the_lpc_curve_meets_the_pd_curve_at_a_fold_flip_and_ends_at_the_gh() {
    use jeffcott::continuation::codim2::{run_curve, CurveKind};
    use jeffcott::continuation::equilibria::EqModel;
    let pd = run_cycle_curve(
        params(0.01, 0.1),
        CycleCurveKind::PeriodDoubling,
        (2.2087, 0.1),
        fig6b_box(),
        &settings(),
    )
    .unwrap();
    let hopf = run_curve(
        params(0.01, 0.35),
        EqModel::Rigid,
        CurveKind::Hopf,
        (2.5546, 0.3535),
        fig6b_box(),
        &Settings::default(),
    )
    .unwrap();
    // The two LPC curves: from the LPC of the cycles born near Omega 3.6 at mu_o 0.216
    // (through the PD curve's upper LPPD) and from that of the cycles born near 3.4 at
    // mu_o 0.02405 (through its lower one).
    let upper = lpc_between_lppd_and_gh(&pd, &hopf, (3.82, 0.216), true);
    let lower = lpc_between_lppd_and_gh(&pd, &hopf, (3.4, 0.02405), false);
    // docs/cycle-curves.md prints these numbers.
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cycle-curves.md"),
    )
    .unwrap();
    let flat = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    let pt = |p: (f64, f64)| format!("`({:.6}, {:.6})`", p.0, p.1);
    // The GH points to 5 decimals: they are zeros of l1, a third-order difference whose
    // error moves them by about 1e-6 (1.3e-6 in Omega at the upper one when Newton's
    // stopping rule changed on 2026-12-25, the curve's points moving by 1e-10); so d / a^2
    // to 2 (at a = 0.03, d = 6e-4, that move is 2e-3 of it).
    let pt5 = |p: (f64, f64)| format!("`({:.5}, {:.5})`", p.0, p.1);
    for want in [
        format!("{} and {}", pt(upper.lppd), pt(lower.lppd)),
        pt5(upper.gh),
        pt5(lower.gh),
        format!(
            "`d / a^2` between {:.2} and {:.2}",
            upper.ratios.0, upper.ratios.1
        ),
        format!(
            "between {:.2} and {:.2} on the second",
            lower.ratios.0, lower.ratios.1
        ),
    ] {
        assert!(
            flat.contains(&want),
            "docs/cycle-curves.md should print {want}"
        );
    }
}

/// What [`lpc_between_lppd_and_gh`] found: the fold-flip point, the `GH` the curve ends
/// at, and the range of `d / a^2` along it.
struct LpcEnds {
    lppd: (f64, f64),
    gh: (f64, f64),
    ratios: (f64, f64),
}

/// The `LPC` curve from `from` against the `PD` curve `pd` and the Hopf curve `hopf`
/// (the test above): its one `LPPD` with `mu_o` above 0.1 (`upper`) or below is the `PD`
/// curve's to 1e-7 and the curves are tangent there; it ends at a `GH` of the Hopf curve
/// with `d / a^2` bounded.
fn lpc_between_lppd_and_gh(
    pd: &jeffcott::continuation::codim2::cycles::CycleCurve,
    hopf: &jeffcott::continuation::codim2::Curve,
    from: (f64, f64),
    upper: bool,
) -> LpcEnds {
    let lpc = run_cycle_curve(
        params(0.01, from.1),
        CycleCurveKind::Fold,
        from,
        fig6b_box(),
        &settings(),
    )
    .unwrap();
    let at = |c: &jeffcott::continuation::codim2::cycles::CycleCurve| {
        let s: Vec<_> = c
            .specials
            .iter()
            .filter(|s| s.label == "LPPD" && (s.mu_o > 0.1) == upper)
            .collect();
        assert_eq!(s.len(), 1, "{:?}", c.specials);
        assert!(s[0].located);
        s[0].index
    };
    let (i, j) = (at(&lpc), at(pd));
    let (a, b) = (&lpc.points[i], &pd.points[j]);
    eprintln!(
        "LPPD on LPC ({}, {}), on PD ({}, {})",
        a.omega, a.mu_o, b.omega, b.mu_o
    );
    assert!((a.omega - b.omega).abs() < 1e-7 && (a.mu_o - b.mu_o).abs() < 1e-7);
    let dirs = |c: &jeffcott::continuation::codim2::cycles::CycleCurve, k: usize| {
        let (r, z, q) = (&c.points[k - 1], &c.points[k], &c.points[k + 1]);
        let d = |a: &jeffcott::continuation::codim2::cycles::CycleCurvePoint,
                 b: &jeffcott::continuation::codim2::cycles::CycleCurvePoint| {
            (b.omega - a.omega).atan2(b.mu_o - a.mu_o)
        };
        (d(r, q), angle(d(r, z), d(z, q)))
    };
    let ((tl, turn_l), (tp, turn_p)) = (dirs(&lpc, i), dirs(pd, j));
    eprintln!(
        "directions {tl} {tp}: {} within {turn_l} + {turn_p}",
        angle(tl, tp)
    );
    assert!(angle(tl, tp) <= turn_l + turn_p);
    // The GH of the equilibria's Hopf curve nearest the LPC curve's end.
    let end = lpc
        .points
        .iter()
        .find(|q| q.label == "GH")
        .expect("the LPC curve ends at GH");
    let gh = hopf
        .specials
        .iter()
        .filter(|s| s.label == "GH")
        .min_by(|x, y| {
            let d = |s: &&jeffcott::continuation::codim2::CurveSpecial| {
                (s.omega - end.omega).hypot(s.mu_o - end.mu_o)
            };
            d(x).total_cmp(&d(y))
        })
        .unwrap();
    let dist = |q: &jeffcott::continuation::codim2::cycles::CycleCurvePoint| {
        (q.omega - gh.omega).hypot(q.mu_o - gh.mu_o)
    };
    let mut ratios = Vec::new();
    for q in &lpc.points {
        let amp = amplitude(CycleCurveKind::Fold, q);
        if (0.03..0.2).contains(&amp) {
            eprintln!(
                "a {amp:.4} d {:.3e} d/a^2 {:.4}",
                dist(q),
                dist(q) / (amp * amp)
            );
            ratios.push(dist(q) / (amp * amp));
        }
    }
    let a_end = amplitude(CycleCurveKind::Fold, end);
    eprintln!(
        "end ({}, {}) a {a_end} d {:e}; GH ({}, {})",
        end.omega,
        end.mu_o,
        dist(end),
        gh.omega,
        gh.mu_o
    );
    assert!(ratios.len() >= 3, "{ratios:?}");
    let (lo, hi) = ratios
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), r| (l.min(*r), h.max(*r)));
    assert!(hi < 1.5 * lo, "d / a^2 from {lo} to {hi}");
    assert!(
        dist(end) < 2.0 * a_end * a_end,
        "end {:e} from the GH at amplitude {a_end}",
        dist(end)
    );
    LpcEnds {
        lppd: (a.omega, a.mu_o),
        gh: (gh.omega, gh.mu_o),
        ratios: (lo, hi),
    }
}
