//! Periodic orbits by shooting, Floquet multipliers and saltation (issue 12 item 3,
//! issue 17 item 5): closed forms first, then the rotor against finite differences of its
//! non-smooth return map and against long direct simulations.

use jeffcott::continuation::periodic::branch;
use jeffcott::continuation::periodic::hopf::{first_cycle, locate_hopf, solve_at_amplitude};
use jeffcott::continuation::periodic::variational::{
    augmented_start, flow_with_derivative, SmoothField,
};
use jeffcott::continuation::periodic::*;
use jeffcott::continuation::ContinuationError;
use jeffcott::ode::Options;
use jeffcott::{FrictionLaw, Params};

/// Stuart-Landau (the Hopf normal form): `r' = r (mu - r^2)`, `phi' = w + b r^2`, in
/// Cartesian coordinates. Cycle `r = sqrt(mu)`, period `2 pi / (w + b mu)`, multipliers
/// `1` and `exp(-2 mu T)`.
#[derive(Clone)]
struct StuartLandau {
    w: f64,
    b: f64,
}

struct SlField {
    mu: f64,
    w: f64,
    b: f64,
}

impl SmoothField for SlField {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, _t: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        let (x, y) = (z[0], z[1]);
        let r2 = x * x + y * y;
        let (a, om) = (self.mu - r2, self.w + self.b * r2);
        f[0] = a * x - om * y;
        f[1] = om * x + a * y;
        jac[0] = a - 2.0 * x * x - 2.0 * self.b * x * y;
        jac[1] = -2.0 * x * y - om - 2.0 * self.b * y * y;
        jac[2] = om + 2.0 * self.b * x * x - 2.0 * x * y;
        jac[3] = 2.0 * self.b * x * y + a - 2.0 * y * y;
    }
}

fn tight() -> Options {
    Options {
        rtol: 1e-12,
        atol: 1e-13,
        ..Options::default()
    }
}

impl PeriodicFlow for StuartLandau {
    fn dim(&self) -> usize {
        2
    }
    fn flow(
        &self,
        mu: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let field = SlField {
            mu,
            w: self.w,
            b: self.b,
        };
        let sol = flow_with_derivative(&field, 0.0, &augmented_start(z0), t, &tight(), &[])
            .map_err(|e| ContinuationError::Solver(e.to_string()))?;
        let z = sol.y_final[..2].to_vec();
        let (mut f, mut j) = (vec![0.0; 2], vec![0.0; 4]);
        field.eval(t, &z, &mut f, &mut j);
        Ok(FlowMap {
            z,
            phi: variational.then(|| sol.y_final[2..].to_vec()),
            f_end: f,
        })
    }
    fn phase(&self, _mu: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        (z0[1], vec![0.0, 1.0])
    }
}

#[test]
fn stuart_landau_cycle_period_and_multipliers_are_the_closed_form() {
    let sl = StuartLandau { w: 1.0, b: 0.5 };
    let prob = Shooting(sl.clone());
    for mu in [0.04, 0.25, 1.0] {
        let t_exact = std::f64::consts::TAU / (1.0 + 0.5 * mu);
        // Start 20 % off in amplitude and 10 % in period.
        let (u, _) =
            newton_fixed_p(&prob, &[1.2 * mu.sqrt(), 0.0, 1.1 * t_exact], mu, 1e-12, 30).unwrap();
        // Newton converges to the integration error: DOP853 at rtol 1e-12 over one period.
        assert!(
            (u[0] - mu.sqrt()).abs() < 1e-10,
            "amplitude {} vs {}",
            u[0],
            mu.sqrt()
        );
        assert!(
            (u[2] - t_exact).abs() < 1e-10,
            "period {} vs {t_exact}",
            u[2]
        );
        let m = sl.flow(mu, &u[..2], u[2], true).unwrap().phi.unwrap();
        let fl = floquet(&m, 2, true);
        // Trivial multiplier: the flow's error along the orbit, ~rtol.
        assert!(fl.trivial_error() < 1e-9, "trivial {}", fl.trivial_error());
        let (re, im) = fl.nontrivial()[0];
        let exact = (-2.0 * mu * t_exact).exp();
        assert!(
            (re - exact).abs() < 1e-9 && im.abs() < 1e-12,
            "{re} vs {exact}"
        );
    }
}

/// Fig. 7(b)'s parameters: `zeta_t = 0.01`, Coulomb `mu_o = 0.1`.
fn fig7b() -> RigidCycles {
    let mut base = Params {
        zeta_t: 0.01,
        ..Params::default()
    };
    base.friction.law = FrictionLaw::Coulomb { mu_o: 0.1 };
    RigidCycles {
        base,
        param: CycleParam::Omega,
        opts: OrbitOptions::default(),
    }
}

/// Central-difference monodromy of the (non-smooth) flow map over `t`.
fn fd_monodromy(sys: &RigidCycles, p: f64, z0: &[f64], t: f64, h: f64) -> [f64; 16] {
    let mut m = [0.0; 16];
    for j in 0..4 {
        let (mut zp, mut zm) = (z0.to_vec(), z0.to_vec());
        zp[j] += h;
        zm[j] -= h;
        let a = sys.orbit(p, &zp, t, false).unwrap().z;
        let b = sys.orbit(p, &zm, t, false).unwrap().z;
        for i in 0..4 {
            m[i * 4 + j] = (a[i] - b[i]) / (2.0 * h);
        }
    }
    m
}

fn assert_monodromy(sys: &RigidCycles, p: f64, u: &[f64]) -> CycleInfo {
    let end = sys.orbit(p, &u[..4], u[4], true).unwrap();
    let m = end.phi.unwrap();
    // h = 1e-4: truncation h^2 |phi'''| ~ 1e-8 |phi'''|; rounding of the runs (rtol 1e-11,
    // errors correlated between neighbouring starts) / h ~ 1e-7.
    // Central differences: error c h^2 (truncation) plus the runs' rounding (rtol 1e-11,
    // errors correlated between neighbouring starts) over h. At h = 1e-4 the truncation
    // alone can reach 1e-5 on orbits with a slip reversal, so the test asks for the h^2
    // rate: from h = 1e-4 to 1e-5 the distance falls by 100 (at least 30 allowed for the
    // rounding part), down to below 1e-6.
    let diff = |h: f64| {
        let fd = fd_monodromy(sys, p, &u[..4], u[4], h);
        let scale = fd.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        (0..16).map(|k| (m[k] - fd[k]).abs()).fold(0.0, f64::max) / scale
    };
    let (d4, d5) = (diff(1e-4), diff(1e-5));
    assert!(
        d5 < 1e-6,
        "M vs central differences: {d4:e} at h = 1e-4, {d5:e} at 1e-5"
    );
    assert!(
        d4 < 1e-6 || d5 < d4 / 30.0,
        "no h^2 convergence: {d4:e} -> {d5:e}"
    );
    let info = cycle_info(sys, u, p).unwrap();
    // M f(z0) = f(z0) exactly for the exact flow; here to the integration tolerance.
    assert!(
        info.floquet.trivial_error() < 1e-8,
        "trivial multiplier off by {}",
        info.floquet.trivial_error()
    );
    info
}

#[test]
fn hopf_born_cycle_monodromy_matches_finite_differences() {
    let sys = fig7b();
    let h = locate_hopf(&sys, 1.9, 2.3, 1e-12).expect("a Hopf point of Fig. 7(b)");
    let (u, p) = first_cycle(&sys, &h, 0.5, 1e-11).unwrap();
    let info = assert_monodromy(&sys, p, &u);
    assert_eq!(info.switches, 0);
}

/// The Fig. 7(b) branch followed in amplitude from the Hopf point (steps of 0.1 in
/// `<e, z0 - z_e>`, secant predictor) up to `eps_end`.
fn branch_to(sys: &RigidCycles, eps_end: f64) -> (Vec<f64>, f64) {
    let h = locate_hopf(sys, 1.9, 2.3, 1e-12).unwrap();
    let (mut u, mut p) = first_cycle(sys, &h, 0.1, 1e-11).unwrap();
    let (mut up, mut pp) = (u.clone(), p);
    let n = ((eps_end - 0.1) / 0.1).round() as usize;
    for k in 1..=n {
        let eps = 0.1 + 0.1 * k as f64;
        let gu: Vec<f64> = (0..5).map(|i| 2.0 * u[i] - up[i]).collect();
        let (un, pn) = solve_at_amplitude(sys, &h, eps, gu, 2.0 * p - pp, 1e-11).unwrap();
        (up, pp) = (u, p);
        (u, p) = (un, pn);
    }
    (u, p)
}

#[test]
fn monodromy_through_stick_entry_and_exit_matches_finite_differences() {
    let sys = fig7b();
    // Far out on the branch the twist oscillation makes v_rel reach 0 (past grazing: the
    // constraint force is negative there, but the flow and its switches are still defined).
    let (u, p) = branch_to(&sys, 4.2);
    let end = sys.orbit(p, &u[..4], u[4], true).unwrap();
    assert!(end
        .switches
        .iter()
        .any(|s| s.to == jeffcott::stick_slip::Mode::Stick));
    assert!(!end.switches.is_empty(), "no switch on this orbit");
    let info = assert_monodromy(&sys, p, &u);
    // Sticking collapses one direction (the entry saltation projects onto v_rel = 0).
    assert!(info
        .floquet
        .multipliers
        .iter()
        .any(|(re, im)| re.hypot(*im) < 1e-10));
}

use jeffcott::continuation::arclength::Settings;
use jeffcott::continuation::periodic::branch::{
    continue_cycles, start_at_hopf, start_at_pd, CycleBranch,
};

fn fig7b_branch(sys: &RigidCycles) -> CycleBranch {
    let h = locate_hopf(sys, 1.9, 2.3, 1e-12).unwrap();
    let start = start_at_hopf(sys, &h, 0.05).unwrap();
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        p_min: 2.0,
        p_max: 3.0,
        ..Settings::default()
    };
    continue_cycles(sys, &start, &set).unwrap()
}

#[test]
fn hopf_point_equals_the_bisected_eigenvalue_crossing() {
    let sys = fig7b();
    let h = locate_hopf(&sys, 1.9, 2.3, 1e-12).unwrap();
    // maps::torsion bisects the spectral abscissa of the regularised model's difference
    // Jacobian: independent of the exact-friction dual Jacobian used here. Both to 1e-12.
    // Its law is regularised: with the paper's delta_f = 1e8, mu at v = 0.22 falls short of
    // mu_o by 2 mu_o / (pi delta_f v) = 3e-9 and the Hopf point moves by 5e-8; with
    // delta_f = 1e14 by 5e-14.
    let mut p = sys.base;
    p.friction.sign = jeffcott::SignModel::Regularised { delta_f: 1e14 };
    let base = jeffcott::maps::MapBase::new(p);
    let w = jeffcott::maps::torsion::hopf_in_omega(&base, 0.1, 1.9, 2.3, 1e-12).unwrap();
    assert!((h.p - w).abs() < 1e-8, "{} vs {w}", h.p);
}

#[test]
fn amplitude_grows_like_the_square_root_of_the_distance_to_hopf() {
    let sys = fig7b();
    let h = locate_hopf(&sys, 1.9, 2.3, 1e-13).unwrap();
    // p - p_H is even in the amplitude eps (eps -> -eps is the same orbit half a period
    // on), so p - p_H = c eps^2 (1 + O(eps^2)) and amplitude^2 / (p - p_H) tends to a
    // constant with relative corrections O(eps^2) ~ 1e-3 for eps <= 0.04 (coefficients of
    // order 1 in the eigenvector's units).
    let ratio = |eps: f64| {
        let (u, p) = first_cycle(&sys, &h, eps, 1e-13).unwrap();
        let a = cycle_info(&sys, &u, p).unwrap().amplitude_theta;
        assert!(
            p > h.p,
            "the cycle lies on the unstable side Omega > Omega_H (supercritical)"
        );
        a * a / (p - h.p)
    };
    let (r1, r2) = (ratio(0.02), ratio(0.04));
    assert!((r1 / r2 - 1.0).abs() < 1e-2, "{r1} vs {r2}");
}

#[test]
fn cycle_branch_special_points_pd_and_grazing() {
    let sys = fig7b();
    let b = fig7b_branch(&sys);
    for pt in &b.points {
        // Every point: M f(z0) = f(z0) to the integration tolerance.
        assert!(
            pt.info.floquet.trivial_error() < 1e-8,
            "trivial {} at {}",
            pt.info.floquet.trivial_error(),
            pt.p
        );
    }
    let pd = b
        .points
        .iter()
        .find(|q| q.label == "PD")
        .expect("a PD point");
    // Located to 1e-9 in arclength: the critical multiplier is -1 to |d mu/ds| 1e-9.
    let crit = pd
        .info
        .floquet
        .nontrivial()
        .iter()
        .map(|(re, im)| (re + 1.0).hypot(*im))
        .fold(f64::INFINITY, f64::min);
    assert!(crit < 1e-6, "PD multiplier off -1 by {crit}");
    let gr = b.points.last().unwrap();
    assert_eq!(gr.label, "GR");
    assert!(
        gr.info.f_n_min.abs() < 1e-6,
        "f_n_min {} at GR",
        gr.info.f_n_min
    );
    // The doubled orbit from PD has twice the period there: T2 - 2 T is O(eps^2) in the
    // amplitude eps along the critical eigenvector, so quartered when eps halves.
    let d = |eps: f64| {
        let s = start_at_pd(&sys, &pd.u, pd.p, eps).unwrap();
        s.u[4] - 2.0 * pd.info.period
    };
    let (d1, d2) = (d(0.02), d(0.01));
    assert!(
        d1.abs() < 1e-3 && (d1 / d2 - 4.0).abs() < 0.5,
        "T2 - 2T: {d1} at 0.02, {d2} at 0.01"
    );
    // The rows and special points of the output files.
    let rows = jeffcott::continuation::periodic::branch::cycle_rows(&sys, &b);
    assert_eq!(rows.len(), b.points.len());
    assert!(rows
        .iter()
        .all(|r| r.stable == (r.max_multiplier <= 1.0) && r.mu_o == 0.1));
    let sp = jeffcott::continuation::periodic::branch::cycle_specials(&sys, &b);
    let pd_row = sp.iter().find(|s| s.kind == "PD").unwrap();
    assert_eq!(pd_row.critical_multipliers.len(), 1);
    assert!((pd_row.critical_multipliers[0].0 + 1.0).abs() < 1e-6);
}

/// A stable cycle of the branch against a long direct simulation of the rigid model in its
/// own (inertial) coordinates by the event-driven stick-slip integrator: the period between
/// section crossings, the extrema of theta, of gamma - Omega tau and of F_n over the last
/// period, after 40 periods.
#[test]
fn branch_cycle_equals_a_long_direct_simulation() {
    use jeffcott::model::ContactModel;
    use jeffcott::ode::{Direction, Event};
    use jeffcott::stick_slip::{integrate, observables, ExactOptions};
    let sys = fig7b();
    let b = fig7b_branch(&sys);
    // The first point past Omega = 2.15, between the Hopf and PD points: stable.
    let pt = b.points.iter().find(|q| q.p > 2.15).unwrap();
    assert_eq!(pt.info.floquet.n_unstable(), 0);
    let mut params = sys.base;
    params.omega = pt.p;
    params.friction.sign = jeffcott::SignModel::Exact;
    let model = jeffcott::RigidContactModel::new(params).unwrap();
    let w = params.omega;
    let f_n = |t: f64, y: &[f64]| observables(&model, t, y).f_n;
    let f_n_rate = |t: f64, y: &[f64]| {
        let mu = observables(&model, t, y).mu;
        let mut f = [0.0; 4];
        model.rhs_mu(t, y, mu, &mut f);
        let h = 1e-5;
        let yp: Vec<f64> = (0..4).map(|i| y[i] + h * f[i]).collect();
        let ym: Vec<f64> = (0..4).map(|i| y[i] - h * f[i]).collect();
        (f_n(t + h, &yp) - f_n(t - h, &ym)) / (2.0 * h)
    };
    let events = [
        Event::new("section", Direction::Falling, move |_, y: &[f64]| y[2] - w),
        Event::new("theta", Direction::Either, |_, y: &[f64]| y[3]),
        Event::new("gamma", Direction::Either, move |_, y: &[f64]| y[2] - w),
        Event::new("f_n-min", Direction::Rising, f_n_rate),
    ];
    let mut opts = ExactOptions::default();
    opts.ode.rtol = 1e-12;
    opts.ode.atol = 1e-12;
    let y0 = jeffcott::dynamics::frame::PsiFrame::to_model(&pt.u[..4]);
    let sol = integrate(
        &model,
        0.0,
        &y0,
        40.0 * pt.info.period + 1e-3,
        &opts,
        &jeffcott::ode::OutputTimes::None,
        &events,
    )
    .unwrap();
    let sections: Vec<f64> = sol
        .events
        .iter()
        .filter(|e| e.index == 0)
        .map(|e| e.t)
        .collect();
    let (ta, tb) = (sections[sections.len() - 2], sections[sections.len() - 1]);
    let last: Vec<_> = sol
        .events
        .iter()
        .filter(|e| e.t >= ta && e.t <= tb)
        .collect();
    let range = |v: Vec<f64>| {
        v.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b))
            - v.iter().fold(f64::INFINITY, |a, b| a.min(*b))
    };
    let th = range(
        last.iter()
            .filter(|e| e.index == 1)
            .map(|e| e.y[1])
            .collect(),
    );
    let g = range(
        last.iter()
            .filter(|e| e.index == 2)
            .map(|e| e.y[0] - w * e.t)
            .collect(),
    );
    let fmin = last
        .iter()
        .filter(|e| e.index == 3)
        .map(|e| f_n(e.t, &e.y))
        .fold(f64::INFINITY, f64::min);
    // Both integrations at rtol 1e-11..1e-12 over 40 periods of a stable orbit: errors
    // ~1e-9, far inside the 1e-6.
    assert!(
        (tb - ta - pt.info.period).abs() < 1e-6,
        "period {} vs {}",
        tb - ta,
        pt.info.period
    );
    assert!(
        (0.5 * th - pt.info.amplitude_theta).abs() < 1e-6,
        "theta {} vs {}",
        0.5 * th,
        pt.info.amplitude_theta
    );
    assert!(
        (0.5 * g - pt.info.amplitude_gamma).abs() < 1e-6,
        "gamma {} vs {}",
        0.5 * g,
        pt.info.amplitude_gamma
    );
    assert!(
        (fmin - pt.info.f_n_min).abs() < 1e-6,
        "f_n_min {fmin} vs {}",
        pt.info.f_n_min
    );
}

/// Fig. 7(a): `zeta_t = 0`, Coulomb `mu_o = 0.35`; the Hopf cycles grow as `Omega` falls.
#[test]
fn fig7a_branch_carries_on_through_stick_and_slip_reversal_to_grazing() {
    use jeffcott::stick_slip::Mode;
    let mut base = Params {
        zeta_t: 0.0,
        ..Params::default()
    };
    base.friction.law = FrictionLaw::Coulomb { mu_o: 0.35 };
    let sys = RigidCycles {
        base,
        param: CycleParam::Omega,
        opts: OrbitOptions::default(),
    };
    let h = locate_hopf(&sys, 2.0, 3.0, 1e-12).unwrap();
    let start = start_at_hopf(&sys, &h, 0.05).unwrap();
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        p_min: 1.0,
        p_max: 2.6,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = continue_cycles(&sys, &start, &set).unwrap();
    assert!(
        !b.kinks.is_empty(),
        "the onset of stick is a kink of the branch"
    );
    let gr = b.points.last().unwrap();
    assert_eq!(gr.label, "GR", "ended by {:?}", b.end);
    assert!(gr.info.f_n_min.abs() < 1e-6);
    // A point past the stick interval's disappearance: slip reversals only (crossings).
    let modes = |q: &jeffcott::continuation::periodic::branch::CyclePoint| {
        sys.orbit(q.p, &q.u[..4], q.u[4], false).unwrap().switches
    };
    let q = b
        .points
        .iter()
        .rev()
        .find(|q| {
            let s = modes(q);
            !s.is_empty()
                && s.iter().all(|s| s.to != Mode::Stick)
                && s.iter().any(|s| s.to == Mode::SlipNegative)
        })
        .expect("a cycle with slip reversal and no stick");
    assert_monodromy(&sys, q.p, &q.u);
}

/// The subcritical normal form `r' = r (mu + r^2 - r^4)`, `phi' = w`: cycles at
/// `mu = r^4 - r^2`, a fold of cycles (LPC) at `mu = -1/4`, `r^2 = 1/2`, period `2 pi / w`.
#[derive(Clone)]
struct Subcritical {
    w: f64,
    /// Corrected by Broyden's method (as the rotor's cycles) instead of Newton.
    quasi: bool,
}

struct SubField {
    mu: f64,
    w: f64,
}

impl SmoothField for SubField {
    fn dim(&self) -> usize {
        2
    }
    fn eval(&self, _t: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        let (x, y) = (z[0], z[1]);
        let r2 = x * x + y * y;
        let a = self.mu + r2 - r2 * r2;
        let g = 2.0 * (1.0 - 2.0 * r2); // d a / d(x, y) = g (x, y)
        f[0] = a * x - self.w * y;
        f[1] = self.w * x + a * y;
        jac.copy_from_slice(&[
            a + g * x * x,
            g * x * y - self.w,
            self.w + g * x * y,
            a + g * y * y,
        ]);
    }
}

impl PeriodicFlow for Subcritical {
    fn dim(&self) -> usize {
        2
    }
    fn flow(
        &self,
        mu: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let field = SubField { mu, w: self.w };
        let sol = flow_with_derivative(&field, 0.0, &augmented_start(z0), t, &tight(), &[])
            .map_err(|e| ContinuationError::Solver(e.to_string()))?;
        let z = sol.y_final[..2].to_vec();
        let (mut f, mut j) = (vec![0.0; 2], vec![0.0; 4]);
        field.eval(t, &z, &mut f, &mut j);
        Ok(FlowMap {
            z,
            phi: variational.then(|| sol.y_final[2..].to_vec()),
            f_end: f,
        })
    }
    fn phase(&self, _mu: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        (z0[1], vec![0.0, 1.0])
    }
    fn quasi_newton(&self) -> bool {
        self.quasi
    }
}

struct Fold;
impl jeffcott::continuation::TestFunctions<Shooting<Subcritical>> for Fold {
    fn names(&self) -> Vec<String> {
        vec!["LPC".into()]
    }
    fn eval(
        &self,
        prob: &Shooting<Subcritical>,
        _: &[f64],
        _: f64,
        t: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        use jeffcott::continuation::ContinuationProblem;
        Ok(vec![t[prob.dim()]])
    }
}

/// With Newton's corrector and with Broyden's (the rotor's, `quasi_newton`), the same
/// closed form.
#[test]
fn fold_of_cycles_of_the_subcritical_normal_form_is_located_at_the_closed_form() {
    for quasi in [false, true] {
        fold_of_cycles_at_the_closed_form(quasi);
    }
}

fn fold_of_cycles_at_the_closed_form(quasi: bool) {
    let prob = Shooting(Subcritical { w: 1.0, quasi });
    let mu0 = -0.2;
    let r0 = ((1.0 + (1.0f64 + 4.0 * mu0).sqrt()) / 2.0).sqrt(); // the outer (stable) cycle
    let start = jeffcott::continuation::Start {
        u: vec![r0, 0.0, std::f64::consts::TAU],
        p: mu0,
        tangent: None,
    };
    let set = Settings {
        direction: -1.0,
        p_min: -1.0,
        p_max: 0.5,
        max_points: 60,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = jeffcott::continuation::continue_branch(&prob, &Fold, &start, &set).unwrap();
    let lpc = b
        .specials
        .iter()
        .find(|s| s.label == "LPC")
        .expect("a fold of cycles");
    // Located to locate_tol = 1e-9 in arclength; at a fold p is quadratic in s, so p is
    // found to far better than that, and r (|dr/ds| <= 1) to 1e-9.
    assert!(
        (lpc.point.p + 0.25).abs() < 1e-8 && lpc.located,
        "LPC at mu = {} (quasi-Newton {quasi})",
        lpc.point.p
    );
    assert!(
        (lpc.point.u[0] - 0.5f64.sqrt()).abs() < 1e-8,
        "r = {}",
        lpc.point.u[0]
    );
    assert!((lpc.point.u[2] - std::f64::consts::TAU).abs() < 1e-9);
}

/// Stuart-Landau times a linear focus `u' = sigma u - nu v`, `v' = nu u + sigma v`
/// (uncoupled): the cycle `r = sqrt(mu)` has the multipliers 1, `exp(-2 mu T)` and
/// `exp((sigma +- i nu) T)`, so continuing in `p = sigma` the complex pair crosses the unit
/// circle at `sigma = 0` (a Neimark-Sacker point) with multipliers `exp(+- i nu T)`.
#[derive(Clone)]
struct SlFocus {
    mu: f64,
    nu: f64,
    /// Corrected by Broyden's method (as the rotor's cycles) instead of Newton.
    quasi: bool,
}

struct SlFocusField {
    mu: f64,
    nu: f64,
    sigma: f64,
}

impl SmoothField for SlFocusField {
    fn dim(&self) -> usize {
        4
    }
    fn eval(&self, t: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        let sl = SlField {
            mu: self.mu,
            w: 1.0,
            b: 0.0,
        };
        let (mut f2, mut j2) = ([0.0; 2], [0.0; 4]);
        sl.eval(t, &z[..2], &mut f2, &mut j2);
        f[0] = f2[0];
        f[1] = f2[1];
        f[2] = self.sigma * z[2] - self.nu * z[3];
        f[3] = self.nu * z[2] + self.sigma * z[3];
        jac.fill(0.0);
        jac[0] = j2[0];
        jac[1] = j2[1];
        jac[4] = j2[2];
        jac[5] = j2[3];
        jac[10] = self.sigma;
        jac[11] = -self.nu;
        jac[14] = self.nu;
        jac[15] = self.sigma;
    }
}

impl PeriodicFlow for SlFocus {
    fn dim(&self) -> usize {
        4
    }
    fn flow(
        &self,
        sigma: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let field = SlFocusField {
            mu: self.mu,
            nu: self.nu,
            sigma,
        };
        let sol = flow_with_derivative(&field, 0.0, &augmented_start(z0), t, &tight(), &[])
            .map_err(|e| ContinuationError::Solver(e.to_string()))?;
        let z = sol.y_final[..4].to_vec();
        let (mut f, mut j) = (vec![0.0; 4], vec![0.0; 16]);
        field.eval(t, &z, &mut f, &mut j);
        Ok(FlowMap {
            z,
            phi: variational.then(|| sol.y_final[4..].to_vec()),
            f_end: f,
        })
    }
    fn phase(&self, _: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        (z0[1], vec![0.0, 1.0, 0.0, 0.0])
    }
    fn quasi_newton(&self) -> bool {
        self.quasi
    }
}

struct Torus;
impl jeffcott::continuation::TestFunctions<Shooting<SlFocus>> for Torus {
    fn names(&self) -> Vec<String> {
        vec!["PD".into(), "NS".into()]
    }
    fn eval(
        &self,
        prob: &Shooting<SlFocus>,
        u: &[f64],
        p: f64,
        _: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let m = prob.0.flow(p, &u[..4], u[4], true)?.phi.unwrap();
        let f = floquet(&m, 4, true);
        Ok(vec![branch::pd_test(&f), branch::ns_test(&f)])
    }
}

/// With Newton's corrector and with Broyden's (the rotor's, `quasi_newton`), the same
/// closed form.
#[test]
fn torus_point_of_a_product_system_is_located_at_the_closed_form() {
    for quasi in [false, true] {
        torus_point_at_the_closed_form(quasi);
    }
}

fn torus_point_at_the_closed_form(quasi: bool) {
    let sys = SlFocus {
        mu: 0.5,
        nu: 0.7,
        quasi,
    };
    let prob = Shooting(sys.clone());
    let t = std::f64::consts::TAU;
    let start = jeffcott::continuation::Start {
        u: vec![0.5f64.sqrt(), 0.0, 0.0, 0.0, t],
        p: -0.1,
        tangent: None,
    };
    let set = Settings {
        ds: 0.02,
        p_min: -0.1,
        p_max: 0.1,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = jeffcott::continuation::continue_branch(&prob, &Torus, &start, &set).unwrap();
    assert!(
        b.specials.iter().all(|s| s.label != "PD"),
        "no multiplier passes -1 here"
    );
    let ns = b
        .specials
        .iter()
        .find(|s| s.label == "NS")
        .expect("an NS point");
    // Located to 1e-9 in arclength, the branch being the line sigma = s.
    assert!(
        ns.point.p.abs() < 1e-8 && ns.located,
        "NS at sigma = {} (quasi-Newton {quasi})",
        ns.point.p
    );
    let m = sys
        .flow(ns.point.p, &ns.point.u[..4], ns.point.u[4], true)
        .unwrap()
        .phi
        .unwrap();
    let f = floquet(&m, 4, true);
    let (re, im) = f.nontrivial()[0];
    let angle = 0.7 * t;
    // exp(+- i nu T) to the integration error (rtol 1e-12) and the location.
    assert!(
        (re - angle.cos()).abs() < 1e-8 && (im.abs() - angle.sin().abs()).abs() < 1e-8,
        "{re} {im}"
    );
}

/// The rotor's cycles with the corrector chosen: Broyden's (`quasi`, what
/// [`RigidCycles`] uses) or Newton's.
#[derive(Clone)]
struct Rotor {
    sys: RigidCycles,
    quasi: bool,
}

impl PeriodicFlow for Rotor {
    fn dim(&self) -> usize {
        4
    }
    fn flow(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        self.sys.flow(p, z0, t, variational)
    }
    fn phase(&self, p: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        self.sys.phase(p, z0)
    }
    fn quasi_newton(&self) -> bool {
        self.quasi
    }
}

/// `PD` and `GR` (terminal) of the cycle branch's test functions.
struct RotorTests;
impl jeffcott::continuation::TestFunctions<Shooting<Rotor>> for RotorTests {
    fn names(&self) -> Vec<String> {
        vec!["PD".into(), "GR".into()]
    }
    fn eval(
        &self,
        prob: &Shooting<Rotor>,
        u: &[f64],
        p: f64,
        _: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let info = cycle_info(&prob.0.sys, u, p)?;
        Ok(vec![branch::pd_test(&info.floquet), info.f_n_min])
    }
    fn terminal(&self, k: usize) -> bool {
        k == 1
    }
}

/// Two correctors, one branch: the Fig. 7(b) cycles from the Hopf point to `GR`, corrected
/// by Broyden's method from the previous point's Jacobian (with the parabolic predictor)
/// and by Newton's (tangent predictor). Their steps differ, but every Broyden point
/// solves the shooting equations (residual, recomputed here, within the Newton
/// tolerance) and the special points are the same: `PD` and `GR` each located to 1e-9 in
/// arclength by both.
#[test]
fn broyden_and_newton_correctors_give_the_same_branch() {
    use jeffcott::continuation::ContinuationProblem;
    let sys = fig7b();
    let h = locate_hopf(&sys, 1.9, 2.3, 1e-12).unwrap();
    let start = start_at_hopf(&sys, &h, 0.05).unwrap();
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        p_min: 2.0,
        p_max: 3.0,
        ..Settings::default()
    };
    let shoot = |quasi: bool| {
        Shooting(Rotor {
            sys: sys.clone(),
            quasi,
        })
    };
    let run = |quasi: bool| {
        jeffcott::continuation::continue_branch(&shoot(quasi), &RotorTests, &start, &set).unwrap()
    };
    let (q, n) = (run(true), run(false));
    assert_eq!(q.end, n.end);
    let mut r = [0.0; 5];
    for a in &q.points {
        shoot(false).residual(&a.u, a.p, &mut r).unwrap();
        let res = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(res <= set.newton_tol, "residual {res} at p = {}", a.p);
    }
    let labels = |b: &jeffcott::continuation::Branch| -> Vec<String> {
        b.specials.iter().map(|s| s.label.clone()).collect()
    };
    assert_eq!(labels(&q), labels(&n));
    assert!(labels(&q).contains(&"PD".to_string()), "{:?}", labels(&q));
    for (a, b) in q.specials.iter().zip(&n.specials) {
        assert!(a.located && b.located, "{} not located", a.label);
        // 1e-9 in arclength each, |dp/ds| <= 1.
        assert!(
            (a.point.p - b.point.p).abs() < 2e-9,
            "{}: {} vs {}",
            a.label,
            a.point.p,
            b.point.p
        );
    }
}
