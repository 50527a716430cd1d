//! The Taylor series method (`ode::taylor`) and the rigid model's Taylor coefficients
//! (`stick_slip`, `ExactOptions::taylor_order`): the convergence order on a problem with a
//! closed form, the dense output, the rigid model's jets against DOP853 on the mode fields
//! themselves, and W2's mode sequence and switch times against DOP853 at rtol 1e-12.

use jeffcott::ode::dop853::Dop853;
use jeffcott::ode::taylor::{div, mul, sin_cos, Taylor};
use jeffcott::ode::{integrate, Direction, Event, OdeSystem, Options, OutputTimes, Stepper};
use jeffcott::stick_slip::{self, ExactOptions, Mode, ModeSystem, StickSlipSolution};
use jeffcott::{Params, RigidContactModel, SignModel};

/// `x' = cos(x) / 2`, `z' = 1 / (4 + t^2)`, `w' = w^2` from `(0, 0, 1/3)`:
/// `x = 2 atan(tanh(t/4))` (the Gudermannian of `t/2`), `z = atan(t/2) / 2`,
/// `w = 1 / (3 - t)`, all with their complex singularities at least 2 away from `[0, 1]`.
/// Its coefficients use the three recurrences `sin_cos`, `div`, `mul`.
struct Closed;

impl Closed {
    fn exact(t: f64) -> [f64; 3] {
        [
            2.0 * (t / 4.0).tanh().atan(),
            0.5 * (t / 2.0).atan(),
            1.0 / (3.0 - t),
        ]
    }
}

impl OdeSystem for Closed {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = 0.5 * y[0].cos();
        dy[1] = 1.0 / (4.0 + t * t);
        dy[2] = y[2] * y[2];
    }
    fn taylor_coefficients(&self, t: f64, y: &[f64], order: usize, out: &mut [f64]) -> bool {
        let l = order + 1;
        let (mut x, mut s, mut c) = (vec![0.0; l], vec![0.0; l], vec![0.0; l]);
        let (mut z, mut den, mut q) = (vec![0.0; l], vec![0.0; l], vec![0.0; l]);
        let mut w = vec![0.0; l];
        x[0] = y[0];
        z[0] = y[1];
        w[0] = y[2];
        // 4 + (t + h)^2 = (4 + t^2) + 2 t h + h^2.
        den[0] = 4.0 + t * t;
        if l > 1 {
            den[1] = 2.0 * t;
        }
        if l > 2 {
            den[2] = 1.0;
        }
        for k in 0..order {
            let (sk, ck) = sin_cos(&x, &s, &c, k);
            s[k] = sk;
            c[k] = ck;
            q[k] = div(if k == 0 { 1.0 } else { 0.0 }, &den, &q, k);
            let f = 1.0 / (k + 1) as f64;
            x[k + 1] = 0.5 * c[k] * f;
            z[k + 1] = q[k] * f;
            w[k + 1] = mul(&w, &w, k) * f;
        }
        for k in 0..l {
            out[3 * k] = x[k];
            out[3 * k + 1] = z[k];
            out[3 * k + 2] = w[k];
        }
        true
    }
}

/// Global error at `t = 1` with the step fixed to `h` (tolerances loose enough that
/// `h_max` sets every step).
fn closed_error(order: usize, h: f64) -> f64 {
    let opts = Options {
        rtol: 1.0,
        atol: 1.0,
        h_max: h,
        ..Options::default()
    };
    let sol = integrate(
        &mut Taylor::new(order),
        &Closed,
        0.0,
        &[0.0, 0.0, 1.0 / 3.0],
        1.0,
        &opts,
        &OutputTimes::None,
        &[],
    )
    .unwrap();
    let e = Closed::exact(1.0);
    sol.y_final
        .iter()
        .zip(e)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// An expansion of order `p` has a local error `O(h^(p+1))`, a global one `O(h^p)`: the
/// observed order from halving the step is `p` (within 0.3) for `p` = 4, 6, 8.
#[test]
fn taylor_converges_at_its_order_on_a_closed_form() {
    for p in [4, 6, 8] {
        let (h1, h2) = (0.1, 0.05);
        let (e1, e2) = (closed_error(p, h1), closed_error(p, h2));
        let rate = (e1 / e2).log2();
        println!(
            "order {p}: error {e1:.3e} at h {h1}, {e2:.3e} at h {h2}, observed order {rate:.2}"
        );
        assert!((rate - p as f64).abs() < 0.3, "order {p}: observed {rate}");
    }
}

/// With its own step control at rtol 1e-10 the method meets the closed form to that level
/// at the end and, by its dense output (the series), at points inside the steps.
#[test]
fn taylor_step_control_and_dense_output_meet_the_closed_form() {
    let opts = Options {
        rtol: 1e-10,
        atol: 1e-12,
        ..Options::default()
    };
    let times: Vec<f64> = (0..=100).map(|i| i as f64 * 0.01).collect();
    let sol = integrate(
        &mut Taylor::new(20),
        &Closed,
        0.0,
        &[0.0, 0.0, 1.0 / 3.0],
        1.0,
        &opts,
        &OutputTimes::Times(times.clone()),
        &[],
    )
    .unwrap();
    let err = sol
        .t
        .iter()
        .zip(&sol.y)
        .flat_map(|(&t, y)| y.iter().zip(Closed::exact(t)).map(|(a, b)| (a - b).abs()))
        .fold(0.0, f64::max);
    println!("order 20, rtol 1e-10: {:?}, max error {err:.2e}", sol.stats);
    assert_eq!(sol.t, times);
    // The solution's components are below 1 on [0, 1]: rtol 1e-10 (with atol 1e-12) bounds
    // the error per step by about 1e-10; three steps.
    assert!(err < 3e-10, "error {err:e}");
    assert!(sol.stats.steps < 30, "{:?}", sol.stats);
}

/// A system without coefficients is refused with an error naming the requirement.
#[test]
fn taylor_refuses_a_system_without_coefficients() {
    struct Plain;
    impl OdeSystem for Plain {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
            dy[0] = -y[0];
        }
    }
    let mut st = Taylor::new(10);
    let e = st
        .init(&Plain, 0.0, &[1.0], 1.0, &Options::default())
        .unwrap_err();
    assert!(format!("{e}").contains("Taylor coefficients"), "{e}");
}

fn w2_model() -> RigidContactModel {
    let mut p = Params::default()
        .with_mu_o(0.054)
        .with_sign(SignModel::Exact);
    p.omega = 0.66;
    p.zeta_t = 0.01;
    RigidContactModel::new(p).unwrap()
}

/// The rigid model's slip and stick jets against DOP853 at rtol 1e-13 on the very mode
/// field (`ModeSystem`, the fields the default DOP853 path integrates): the same state
/// after 2 time units from W2-like states, and the convergence order of fixed steps.
#[test]
fn rigid_mode_jets_integrate_the_mode_fields() {
    let model = w2_model();
    let cubic = {
        let mut p = Params::default().with_sign(SignModel::Exact);
        p.friction.law = jeffcott::FrictionLaw::Cubic {
            mu_o: 0.06,
            mu_m: 0.03,
            v_m: 0.02,
        };
        p.omega = 0.66;
        RigidContactModel::new(p).unwrap()
    };
    let cases: [(&RigidContactModel, Mode, Vec<f64>); 4] = [
        (&model, Mode::SlipNegative, vec![0.3, 0.01, -6.5, 0.02]),
        (&model, Mode::SlipPositive, vec![-1.0, -0.02, -6.7, 0.05]),
        (&model, Mode::Stick, vec![0.2, 0.03, -0.01]),
        (&cubic, Mode::SlipNegative, vec![0.3, 0.01, -6.5, 0.02]),
    ];
    for (m, mode, y0) in cases {
        let sys = ModeSystem::new(m, mode);
        let tight = Options {
            rtol: 1e-13,
            atol: 1e-15,
            ..Options::default()
        };
        let t1 = 2.0;
        let reference = integrate(
            &mut Dop853::new(),
            &sys,
            0.1,
            &y0,
            t1,
            &tight,
            &OutputTimes::None,
            &[],
        )
        .unwrap()
        .y_final;
        let taylor = |order: usize, opts: &Options| {
            integrate(
                &mut Taylor::new(order),
                &sys,
                0.1,
                &y0,
                t1,
                opts,
                &OutputTimes::None,
                &[],
            )
            .unwrap()
            .y_final
        };
        let diff = |a: &[f64]| {
            a.iter()
                .zip(&reference)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        let e = diff(&taylor(24, &tight));
        let fixed = |h: f64| Options {
            rtol: 1.0,
            atol: 1.0,
            h_max: h,
            ..Options::default()
        };
        let (e1, e2) = (
            diff(&taylor(6, &fixed(0.02))),
            diff(&taylor(6, &fixed(0.01))),
        );
        let rate = (e1 / e2).log2();
        println!("{mode:?}: order 24 at rtol 1e-13 {e:.2e}; order 6 fixed steps {e1:.2e} {e2:.2e}, observed order {rate:.2}");
        assert!(e < 1e-10, "{mode:?}: {e:e}");
        assert!((rate - 6.0).abs() < 0.3, "{mode:?}: observed order {rate}");
    }
}

fn w2(rtol: f64, taylor_order: Option<usize>, times: &[f64]) -> StickSlipSolution {
    let opts = ExactOptions {
        ode: Options {
            rtol,
            atol: rtol * 1e-2,
            ..Options::default()
        },
        taylor_order,
        ..ExactOptions::default()
    };
    let out = OutputTimes::Times(times.to_vec());
    stick_slip::integrate(
        &w2_model(),
        0.0,
        &[0.0, 0.0, -6.6, 0.0],
        200.0,
        &opts,
        &out,
        &[],
    )
    .unwrap()
}

/// Largest state difference over the samples, and largest difference of the switch times
/// (the mode sequences must be the same).
fn against(run: &StickSlipSolution, reference: &StickSlipSolution) -> (f64, f64) {
    let modes: Vec<Mode> = run.modes.iter().map(|m| m.mode).collect();
    let ref_modes: Vec<Mode> = reference.modes.iter().map(|m| m.mode).collect();
    assert_eq!(modes, ref_modes, "the same mode sequence");
    let dt = run
        .modes
        .iter()
        .zip(&reference.modes)
        .map(|(a, b)| (a.t_end - b.t_end).abs())
        .fold(0.0, f64::max);
    let err = run
        .y
        .iter()
        .zip(&reference.y)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    (err, dt)
}

/// Issue 16 item 3 on W2 (rigid model, mu_o 0.054, Omega 0.66, zeta_t 0.01, tau 0..200):
/// the Taylor method of order 24 at rtol 1e-8 takes at most 3 steps per mode switch, with
/// the mode sequence of DOP853 at rtol 1e-12 and a state error and switch-time error
/// against it no larger than DOP853's own at rtol 1e-8 (the default path; its numbers are
/// computed here, not copied).
#[test]
fn w2_taylor_three_steps_per_switch_with_dop853_accuracy() {
    let times: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.1).collect();
    let reference = w2(1e-12, None, &times);
    let dop = w2(1e-8, None, &times);
    let taylor = w2(1e-8, Some(24), &times);
    let (e_dop, dt_dop) = against(&dop, &reference);
    let (e_tay, dt_tay) = against(&taylor, &reference);
    let per_switch = taylor.stats.steps as f64 / taylor.switches as f64;
    println!(
        "DOP853 rtol 1e-8: {:?}, {:.2} steps per switch, state error {e_dop:.2e}, switch times {dt_dop:.2e}",
        dop.stats,
        dop.stats.steps as f64 / dop.switches as f64
    );
    println!(
        "Taylor 24 rtol 1e-8: {:?}, {per_switch:.2} steps per switch, state error {e_tay:.2e}, switch times {dt_tay:.2e}",
        taylor.stats
    );
    assert!(per_switch <= 3.0, "{per_switch} steps per switch");
    assert!(
        e_tay <= e_dop,
        "state error {e_tay:e} against DOP853's {e_dop:e}"
    );
    assert!(
        dt_tay <= dt_dop,
        "switch times {dt_tay:e} against DOP853's {dt_dop:e}"
    );
}

/// A user event on the Taylor path (the Poincare section `theta' = 0` falling, as the
/// backward-whirl cycle takes it): on W2 the same crossings as DOP853 at rtol 1e-12, at
/// times no further from them than DOP853's own at rtol 1e-8.
#[test]
fn w2_taylor_user_events_match_the_reference() {
    let section = |rtol: f64, taylor_order: Option<usize>| -> Vec<f64> {
        let opts = ExactOptions {
            ode: Options {
                rtol,
                atol: rtol * 1e-2,
                ..Options::default()
            },
            taylor_order,
            ..ExactOptions::default()
        };
        let ev = Event::new("section", Direction::Falling, |_, y: &[f64]| y[3]);
        let sol = stick_slip::integrate(
            &w2_model(),
            0.0,
            &[0.0, 0.0, -6.6, 0.0],
            200.0,
            &opts,
            &OutputTimes::None,
            &[ev],
        )
        .unwrap();
        sol.events.iter().map(|e| e.t).collect()
    };
    let reference = section(1e-12, None);
    let dop = section(1e-8, None);
    let taylor = section(1e-8, Some(24));
    assert!(reference.len() > 100, "{} crossings", reference.len());
    assert_eq!(dop.len(), reference.len());
    assert_eq!(taylor.len(), reference.len());
    let dev = |v: &[f64]| {
        v.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (d_dop, d_tay) = (dev(&dop), dev(&taylor));
    println!(
        "{} section crossings; time deviation DOP853 {d_dop:.2e}, Taylor 24 {d_tay:.2e}",
        reference.len()
    );
    assert!(d_tay <= d_dop, "Taylor {d_tay:e} against DOP853 {d_dop:e}");
}

/// An order outside 2..=40 is refused, naming the order and the range; through the exact
/// integration the error reaches the caller, and a model without coefficients (the full
/// model) is refused too.
#[test]
fn taylor_refuses_bad_orders_and_models_without_coefficients() {
    for order in [0, 1, 41] {
        let e = Taylor::new(order)
            .init(&Closed, 0.0, &[0.0, 0.0, 0.5], 1.0, &Options::default())
            .unwrap_err();
        let msg = format!("{e}");
        assert!(
            msg.contains("order must be in 2..=40") && msg.contains(&format!("got {order}")),
            "{msg}"
        );
    }
    let start = [0.0, 0.0, -6.6, 0.0];
    let opts = ExactOptions {
        taylor_order: Some(1),
        ..ExactOptions::default()
    };
    let e = stick_slip::integrate(
        &w2_model(),
        0.0,
        &start,
        1.0,
        &opts,
        &OutputTimes::None,
        &[],
    )
    .unwrap_err();
    assert!(format!("{e}").contains("order must be in 2..=40"), "{e}");
    let full = jeffcott::FullModel::new(Params::default().with_sign(SignModel::Exact)).unwrap();
    let opts = ExactOptions {
        taylor_order: Some(24),
        ..ExactOptions::default()
    };
    let w1 = [1.001, 0.0, 0.0, 0.0, -20.0, 0.0];
    let e =
        stick_slip::integrate(&full, 0.0, &w1, 1.0, &opts, &OutputTimes::None, &[]).unwrap_err();
    assert!(format!("{e}").contains("Taylor coefficients"), "{e}");
}

/// A Fig. 9 cell with a tangential stick exit (`Omega` 9.7015, `mu_o` 0.0318, the return of
/// `tests/stick_slip.rs`'s `tangential_stick_exit_leaves_into_slip`, whirl speed about
/// -100): over 20 time units the Taylor path has the mode sequence of DOP853 at rtol 1e-12,
/// and its switch times, drive-phase section times and end state are no further from
/// that reference than DOP853's at rtol 1e-8.
#[test]
fn fig9_cell_with_tangential_exits_matches_the_reference() {
    let mut p = Params::default().with_mu_o(0.005 + 9.0 * 0.295 / 99.0);
    p.omega = 0.1 + 193.0 * 9.9 / 199.0;
    p.friction.sign = SignModel::Exact;
    let m = RigidContactModel::new(p).unwrap();
    let (th, gd, thd) = (
        -0.40410451170044426,
        -100.3607320652562,
        0.33456566883717753,
    );
    let y0 = [th, th, gd, thd];
    let omega = p.omega;
    let run = |rtol: f64, taylor_order: Option<usize>| {
        let section = Event::new("drive-phase", Direction::Rising, move |t, y: &[f64]| {
            (omega * t - y[0] + y[1]).sin()
        });
        let opts = ExactOptions {
            ode: Options {
                rtol,
                atol: rtol * 1e-2,
                ..Options::default()
            },
            taylor_order,
            ..ExactOptions::default()
        };
        stick_slip::integrate(&m, 0.0, &y0, 20.0, &opts, &OutputTimes::None, &[section]).unwrap()
    };
    let reference = run(1e-12, None);
    let dev = |s: &StickSlipSolution| {
        let modes: Vec<Mode> = s.modes.iter().map(|m| m.mode).collect();
        let ref_modes: Vec<Mode> = reference.modes.iter().map(|m| m.mode).collect();
        assert_eq!(modes, ref_modes, "the same mode sequence");
        assert_eq!(
            s.events.len(),
            reference.events.len(),
            "the same section crossings"
        );
        let dt = s
            .modes
            .iter()
            .zip(&reference.modes)
            .map(|(a, b)| (a.t_end - b.t_end).abs())
            .chain(
                s.events
                    .iter()
                    .zip(&reference.events)
                    .map(|(a, b)| (a.t - b.t).abs()),
            )
            .fold(0.0, f64::max);
        let dy = s
            .y_final
            .iter()
            .zip(&reference.y_final)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        (dt, dy)
    };
    let dop = run(1e-8, None);
    let taylor = run(1e-8, Some(24));
    let ((dt_dop, dy_dop), (dt_tay, dy_tay)) = (dev(&dop), dev(&taylor));
    println!(
        "{} switches, {} crossings; DOP853 {:?} times {dt_dop:.2e} end {dy_dop:.2e}; Taylor {:?} times {dt_tay:.2e} end {dy_tay:.2e}",
        reference.switches,
        reference.events.len(),
        dop.stats,
        taylor.stats
    );
    assert!(reference.switches >= 4 && reference.events.len() >= 20);
    assert!(
        dt_tay <= dt_dop,
        "times {dt_tay:e} against DOP853 {dt_dop:e}"
    );
    assert!(
        dy_tay <= dy_dop,
        "end state {dy_tay:e} against DOP853 {dy_dop:e}"
    );
}

/// `MethodChoice::Taylor` through `simulate` (the command line's and Python's path) is the
/// stick-slip integration with `taylor_order` (24 by default): the same states, bit for
/// bit, and the simulation records the method and the order; `auto` stays DOP853 on the
/// rigid model with exact friction.
#[test]
fn simulate_with_method_taylor_is_the_taylor_stick_slip_run() {
    use jeffcott::ode::Method;
    use jeffcott::simulate::{simulate, MethodChoice, ModelKind, SimulationSpec};
    use jeffcott::ContactModel;
    let p = *w2_model().params();
    let mut spec = SimulationSpec::new(ModelKind::Rigid, p, vec![0.0, 0.0, -6.6, 0.0]);
    spec.t_end = 20.0;
    spec.transient = 0.0;
    spec.output_dt = 0.5;
    assert_eq!(spec.method, MethodChoice::Auto);
    assert_eq!(spec.method.resolve(spec.model, &p), Method::Dop853);
    let auto = simulate(&spec).unwrap();
    assert_eq!((auto.method, auto.taylor_order), (Method::Dop853, None));
    for (order, want) in [(None, 24), (Some(30), 30)] {
        spec.method = MethodChoice::Taylor;
        spec.taylor_order = order;
        let sim = simulate(&spec).unwrap();
        assert_eq!((sim.method, sim.taylor_order), (Method::Taylor, Some(want)));
        let opts = ExactOptions {
            ode: Options {
                rtol: spec.rtol,
                atol: spec.atol,
                max_steps: spec.max_steps,
                ..Options::default()
            },
            taylor_order: Some(want),
            ..ExactOptions::default()
        };
        let times = OutputTimes::Times(sim.t.clone());
        let direct =
            stick_slip::integrate(&w2_model(), 0.0, &spec.state, 20.0, &opts, &times, &[]).unwrap();
        assert_eq!(sim.states, direct.y, "order {want}");
        assert_eq!(sim.solver, direct.stats);
        assert_eq!(sim.mode_switches, direct.switches);
    }
}

/// Where the Taylor method does not apply the library's options refuse it, naming the
/// setting and the valid choices: the full model, the regularised law, an order out of
/// range or without the method, the steady-state detection, the basins of the full model.
#[test]
fn method_taylor_is_refused_where_it_does_not_apply() {
    use jeffcott::dynamics::basins::{validate, BasinProblem, BasinSettings};
    use jeffcott::options::{
        BasinOptions, FrictionMode, ParamOptions, SimulateOptions, SteadyOptions,
    };
    use jeffcott::simulate::{MethodChoice, ModelKind};
    use jeffcott::ContactModel;
    let taylor = SimulateOptions {
        model: Some(ModelKind::Rigid),
        method: Some(MethodChoice::Taylor),
        ..SimulateOptions::default()
    };
    assert!(taylor.spec().is_ok());
    let cases = [
        (
            SimulateOptions {
                model: None,
                ..taylor.clone()
            },
            "invalid method: taylor needs the rigid model (--model rigid)",
        ),
        (
            SimulateOptions {
                params: ParamOptions {
                    friction_mode: Some(FrictionMode::Regularised),
                    ..ParamOptions::default()
                },
                ..taylor.clone()
            },
            "invalid method: taylor needs exact friction (--friction-mode exact)",
        ),
        (
            SimulateOptions {
                taylor_order: Some(41),
                ..taylor.clone()
            },
            "invalid taylor_order: must be a whole number in 2..=40, got 41",
        ),
        (
            SimulateOptions {
                taylor_order: Some(1),
                ..taylor.clone()
            },
            "invalid taylor_order: must be a whole number in 2..=40, got 1",
        ),
        (
            SimulateOptions {
                method: None,
                taylor_order: Some(20),
                ..taylor.clone()
            },
            "invalid taylor_order: applies to --method taylor only",
        ),
    ];
    for (o, says) in cases {
        let e = o.spec().unwrap_err();
        assert!(e.contains(says), "{e}");
    }
    let steady = SteadyOptions {
        method: Some(MethodChoice::Taylor),
        ..SteadyOptions::default()
    };
    let e = steady.apply(Default::default()).unwrap_err();
    assert!(
        e.contains("--method taylor applies to simulate and basins"),
        "{e}"
    );
    let e = steady.backward(None, None, true).unwrap_err();
    assert!(
        e.contains("--method taylor applies to simulate and basins"),
        "{e}"
    );
    let settings: BasinSettings = BasinOptions {
        method: Some(MethodChoice::Taylor),
        ..BasinOptions::default()
    }
    .settings()
    .unwrap();
    let p = *w2_model().params();
    let rigid = BasinProblem {
        model: ModelKind::Rigid,
        params: p,
        settings,
    };
    assert!(validate(&rigid).is_ok());
    let full = BasinProblem {
        model: ModelKind::Full,
        ..rigid
    };
    let e = validate(&full).unwrap_err().to_string();
    assert!(
        e.contains("taylor needs the rigid model (--model rigid) with exact friction"),
        "{e}"
    );
}
