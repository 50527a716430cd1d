//! Tests of the variable-order BDF/NDF stepper (`ode::bdf`): the order of each fixed order
//! on a linear problem, stiff references (Robertson, Van der Pol at mu = 1e3 against the
//! published solution and Radau5), event times of closed forms through the shared driver,
//! and the rotor workload W1 against Radau5 at a tight tolerance.

mod common;

use common::{opts, robertson, sci, slope, stiff_cos, vdpol, FnSys, ROBERTSON_40};
use jeffcott::ode::bdf::Bdf;
use jeffcott::ode::radau::Radau5;
use jeffcott::ode::{integrate, Direction, Event, OdeSystem, Options, OutputTimes, Stepper};
use jeffcott::simulate::{simulate, MethodChoice, ModelKind, SimulationSpec};
use jeffcott::{Params, SignModel};
use std::f64::consts::PI;

/// Step `m` from `t0` to `t_end`.
fn run<M: Stepper, S: OdeSystem>(mut m: M, sys: &S, y0: &[f64], t_end: f64, o: &Options) -> M {
    m.init(sys, 0.0, y0, t_end, o).unwrap();
    while m.t() < t_end {
        m.step(sys, t_end).unwrap();
    }
    m
}

/// `y' = A y`, `A = [[-0.5, 2], [-2, -0.5]]`: `y = e^{-t/2} (cos 2t, -sin 2t)` from (1, 0).
fn spiral() -> (FnSys<'static>, impl Fn(f64) -> [f64; 2]) {
    let sys = FnSys::new(2, |_, y, d| {
        d[0] = -0.5 * y[0] + 2.0 * y[1];
        d[1] = -2.0 * y[0] - 0.5 * y[1];
    })
    .jac(|_, _, j| j.copy_from_slice(&[-0.5, 2.0, -2.0, -0.5]));
    let exact = |t: f64| {
        let e = (-0.5 * t).exp();
        [e * (2.0 * t).cos(), -e * (2.0 * t).sin()]
    };
    (sys, exact)
}

#[test]
fn each_fixed_order_converges_at_its_order() {
    let (sys, exact) = spiral();
    let t_end = 2.0;
    for ndf in [false, true] {
        for k in 1..=5usize {
            let steps = [40usize, 80, 160, 320];
            let mut hs = Vec::new();
            let mut errs = Vec::new();
            for &n in &steps {
                let h = t_end / n as f64;
                // The fixed order-k formula starts at t0 = k h from the exact values
                // y(t0 - i h), i = 0..=k (back to t = 0).
                let t0 = k as f64 * h;
                let hist: Vec<Vec<f64>> =
                    (0..=k).map(|i| exact(t0 - i as f64 * h).to_vec()).collect();
                let mut m = if ndf { Bdf::new() } else { Bdf::bdf() };
                m.init(&sys, 0.0, &exact(0.0), t_end, &opts(1e-6, 1e-6))
                    .unwrap();
                m.start_from_history(t0, h, &hist).unwrap();
                while m.t() < t_end {
                    m.step(&sys, t_end).unwrap();
                }
                let want = exact(t_end);
                errs.push((m.y()[0] - want[0]).abs().max((m.y()[1] - want[1]).abs()));
                hs.push(h);
            }
            let p = slope(&hs, &errs);
            println!("ndf {ndf} order {k}: errors {} slope {p:.3}", sci(&errs));
            // A method of order k has global error C h^k: the fitted slope within 0.2 of k
            // (pre-asymptotic slack at the coarsest step; a wrong formula is off by >= 1).
            assert!(
                (p - k as f64).abs() < 0.2,
                "ndf {ndf} order {k}: slope {p}, {errs:?}"
            );
        }
    }
}

#[test]
fn robertson_matches_the_published_solution() {
    let sys = robertson();
    for rtol in [1e-6, 1e-8] {
        let m = run(Bdf::new(), &sys, &[1.0, 0.0, 0.0], 40.0, &opts(rtol, 1e-14));
        let y = m.y();
        let rel: Vec<f64> = (0..3)
            .map(|i| ((y[i] - ROBERTSON_40[i]) / ROBERTSON_40[i]).abs())
            .collect();
        println!(
            "robertson rtol {rtol:.0e}: {:?}, rel errors {}",
            m.stats(),
            sci(&rel)
        );
        for e in &rel {
            // K = 100 as in ode_harness (a modest multiple of the tolerance).
            assert!(*e < 100.0 * rtol, "rtol {rtol}: {rel:?}");
        }
        // The linear invariant y1 + y2 + y3 = 1 is kept by any linear multistep method
        // with exact Newton corrections up to the Newton tolerance (relative 1e-4 of the
        // tolerance scale) and rounding.
        let mass = y.iter().sum::<f64>() - 1.0;
        assert!(mass.abs() < 10.0 * rtol, "{mass}");
    }
}

#[test]
fn van_der_pol_matches_radau5_and_the_published_reference() {
    // Test Set for IVP Solvers, VDPOL (mu = 1e3 scaled to eps = 1e-6 on [0, 2]), y(2) by
    // RADAU at rtol = atol = 1.1e-18.
    let reference = [1.706167732170483, -0.8928097010247975];
    let sys = vdpol();
    let radau = run(Radau5::new(), &sys, &[2.0, 0.0], 2.0, &opts(1e-12, 1e-12));
    let er = (radau.y()[0] - reference[0])
        .abs()
        .max((radau.y()[1] - reference[1]).abs());
    // Radau5 at rtol 1e-12 is the tight reference: within 1e-9 of the published one
    // (as asserted in ode_radau.rs).
    assert!(er < 1e-9, "radau {:?}", radau.y());
    for rtol in [1e-6, 1e-8, 1e-10] {
        let m = run(Bdf::new(), &sys, &[2.0, 0.0], 2.0, &opts(rtol, rtol));
        let e: Vec<f64> = (0..2)
            .map(|i| ((m.y()[i] - radau.y()[i]) / radau.y()[i]).abs())
            .collect();
        println!(
            "vdpol rtol {rtol:.0e}: {:?}, rel errors {}",
            m.stats(),
            sci(&e)
        );
        // The global error of an adaptive method is a modest multiple of the tolerance
        // (K = 100, as for Rodas5P and Radau5 on the same problem).
        assert!(e[0].max(e[1]) < 100.0 * rtol, "rtol {rtol}: {e:?}");
    }
}

#[test]
fn events_are_located_to_the_methods_accuracy() {
    // Harmonic oscillator from (1, 0): y1 = cos t crosses zero at (j + 1/2) pi, with
    // |d y1/dt| = 1 there, so an event time is off by the solution's error.
    let sys = FnSys::new(2, |_, y, d| {
        d[0] = y[1];
        d[1] = -y[0];
    });
    for rtol in [1e-6, 1e-8, 1e-10] {
        let ev = [Event::new("zero", Direction::Either, |_, y: &[f64]| y[0])];
        let o = opts(rtol, rtol);
        let sol = integrate(
            &mut Bdf::new(),
            &sys,
            0.0,
            &[1.0, 0.0],
            20.0,
            &o,
            &OutputTimes::None,
            &ev,
        )
        .unwrap();
        let want: Vec<f64> = (0..6).map(|j| (j as f64 + 0.5) * PI).collect();
        assert_eq!(sol.events.len(), want.len(), "rtol {rtol}");
        let err = sol
            .events
            .iter()
            .zip(&want)
            .map(|(e, w)| (e.t - w).abs())
            .fold(0.0, f64::max);
        let end = (sol.y_final[0] - 20f64.cos()).abs();
        println!(
            "harmonic rtol {rtol:.0e}: event error {err:.2e}, end error {end:.2e}, {:?}",
            sol.stats
        );
        // The dense output is the method's own interpolant: the event times are as
        // accurate as the solution (a factor 10 over the end-point error, which varies
        // with the phase; a lower-order interpolant would be orders of magnitude worse
        // at rtol 1e-10), and within 1000 rtol (K = 100 of the harness, times the 3
        // periods' growth of the error).
        assert!(
            err < 10.0 * end.max(rtol) && err < 1e3 * rtol,
            "rtol {rtol}: {err:e} {end:e}"
        );
    }
    // Stiff: y' = -1e4 (y - cos t) - sin t, y = cos t; y = 1/2 falls at pi/3, rises at 5 pi/3.
    let sys = stiff_cos(1e4);
    let ev = [Event::new("half", Direction::Either, |_, y: &[f64]| {
        y[0] - 0.5
    })];
    let rtol = 1e-8;
    let sol = integrate(
        &mut Bdf::new(),
        &sys,
        0.0,
        &[1.0],
        6.0,
        &opts(rtol, 1e-10),
        &OutputTimes::None,
        &ev,
    )
    .unwrap();
    let want = [PI / 3.0, 5.0 * PI / 3.0];
    assert_eq!(sol.events.len(), 2);
    for (e, w) in sol.events.iter().zip(&want) {
        // |dy/dt| = sin(pi/3) = 0.87 there: time error ~ solution error, K = 100.
        assert!((e.t - w).abs() < 100.0 * rtol, "{} vs {w}", e.t);
    }
}

/// Workload W1 (README "Benchmarks") on `[0, t_end]`, regularised, with `method`.
fn w1(method: MethodChoice, t_end: f64, rtol: f64, atol: f64) -> SimulationSpec {
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Regularised { delta_f: 1e8 };
    let mut s = SimulationSpec::new(ModelKind::Full, p, vec![1.001, 0.0, 0.0, 0.0, -20.0, 0.0]);
    s.method = method;
    s.t_end = t_end;
    s.transient = 0.0;
    s.rtol = rtol;
    s.atol = atol;
    s
}

#[test]
fn w1_matches_radau5_at_a_tight_tolerance() {
    let t_end = 2.0;
    let end = |m, rtol, atol| {
        let s = simulate(&w1(m, t_end, rtol, atol)).unwrap();
        assert!((s.t.last().unwrap() - t_end).abs() < 1e-12);
        (s.states.last().unwrap().clone(), s.solver)
    };
    let (r, rs) = end(MethodChoice::Radau5, 1e-11, 1e-13);
    let (b, bs) = end(MethodChoice::Bdf, 1e-8, 1e-10);
    let (bt, _) = end(MethodChoice::Bdf, 1e-11, 1e-13);
    let d = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    println!(
        "W1 [0, {t_end}]: radau5 1e-11 {rs:?}; bdf 1e-8 {bs:?}, error {:.2e}; bdf 1e-11 vs radau5 {:.2e}",
        d(&b, &r),
        d(&bt, &r)
    );
    // The acceptance for W1 at rtol 1e-8: end state within 1e-3 of a tight
    // reference. The two tight runs (independent methods) agree far better than that.
    assert!(d(&b, &r) < 1e-3, "{b:?} vs {r:?}");
    assert!(d(&bt, &r) < 1e-5, "{bt:?} vs {r:?}");
    // auto picks the BDF for the stiff regularised law.
    let s = simulate(&w1(MethodChoice::Auto, 0.1, 1e-8, 1e-10)).unwrap();
    assert_eq!(s.method, jeffcott::ode::Method::Bdf);
}

/// `MethodChoice::Auto`'s documented rule: the BDF for a stiff regularised law
/// (`delta_f v_scale >= 1e3`) on the full model, Rodas5P for it on the rigid model, DOP853
/// for a mild regularisation and for the exact law on either model.
#[test]
fn auto_picks_by_the_problems_stiff_scales() {
    use jeffcott::ode::Method;
    let with = |sign| Params::default().with_mu_o(0.6).with_sign(sign);
    let reg = |delta_f| with(SignModel::Regularised { delta_f });
    let v_scale = Params::default().v_scale;
    let cases = [
        (ModelKind::Full, reg(1e8), Method::Bdf),
        (ModelKind::Rigid, reg(1e8), Method::Rodas),
        // The threshold itself is stiff.
        (ModelKind::Full, reg(1e3 / v_scale), Method::Bdf),
        (ModelKind::Rigid, reg(1e3 / v_scale), Method::Rodas),
        (ModelKind::Full, reg(0.5e3 / v_scale), Method::Dop853),
        (ModelKind::Rigid, reg(0.5e3 / v_scale), Method::Dop853),
        (ModelKind::Full, with(SignModel::Exact), Method::Dop853),
        (ModelKind::Rigid, with(SignModel::Exact), Method::Dop853),
    ];
    for (model, p, want) in cases {
        assert_eq!(
            MethodChoice::Auto.resolve(model, &p),
            want,
            "{model:?} {:?}",
            p.friction.sign
        );
    }
    // Explicit choices are kept.
    assert_eq!(
        MethodChoice::Bdf.resolve(ModelKind::Rigid, &reg(1e8)),
        Method::Bdf
    );
}
