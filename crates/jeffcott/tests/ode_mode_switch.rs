//! Exact friction: the step a segment starts with after a mode switch (`stick_slip`), on
//! workload W2 (rigid model, Coulomb, mu_o 0.054, Omega 0.66, zeta_t 0.01, state
//! (0, 0, -6.6, 0), tau in [0, 200], README "Benchmarks"): the work per switch (a
//! deterministic count) and the accuracy against a run at rtol 1e-12.

use jeffcott::ode::{Options, OutputTimes};
use jeffcott::stick_slip::{integrate, ExactOptions, StickSlipSolution};
use jeffcott::{Params, RigidContactModel, SignModel};

fn w2(rtol: f64, times: &[f64]) -> StickSlipSolution {
    let mut p = Params::default()
        .with_mu_o(0.054)
        .with_sign(SignModel::Exact);
    p.omega = 0.66;
    p.zeta_t = 0.01;
    let model = RigidContactModel::new(p).unwrap();
    let opts = ExactOptions {
        ode: Options {
            rtol,
            atol: rtol * 1e-2,
            ..Options::default()
        },
        ..ExactOptions::default()
    };
    let out = OutputTimes::Times(times.to_vec());
    integrate(&model, 0.0, &[0.0, 0.0, -6.6, 0.0], 200.0, &opts, &out, &[]).unwrap()
}

#[test]
fn w2_work_per_switch_and_accuracy_against_rtol_1e12() {
    let times: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.1).collect();
    let reference = w2(1e-12, &times);
    // The command line's tolerances (rtol 1e-8, atol 1e-10).
    let run = w2(1e-8, &times);
    assert_eq!(run.switches, reference.switches, "same mode sequence");
    let err = run
        .y
        .iter()
        .zip(&reference.y)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    let per_switch = run.stats.steps as f64 / run.switches as f64;
    println!(
        "W2 exact rtol 1e-8: {:?}, {} switches, {per_switch:.2} steps per switch, max error {err:.2e}",
        run.stats, run.switches
    );
    // Issue 16 item 3 asks for at most 3 steps per switch with the accuracy unchanged. Not
    // reached with DOP853 (the Taylor method of order 24 reaches it, 2.51 per switch with a
    // tenth of the error: `tests/ode_taylor.rs`): the segments are accuracy-limited, not
    // start-limited. DOP853's step inside a
    // segment (the median of the steps that are neither a segment's first nor its last) is
    // 0.085 in both modes, for stick phases of 0.49 (5.8 such steps, median) and slip phases
    // of 0.38 (4.5 steps): about 5 steps per switch at that step, whatever the first step
    // (`cargo run --release -p jeffcott --example w2_segments -- 1e-8`, 2026-12-15). Starting
    // each segment with the step its own mode took last time (instead of the step carried
    // over from the other mode) took 2 301 steps (5.0 per switch) but raised the error from
    // 2.7e-7 to 9.6e-7, so it was not kept.
    // These two bounds guard the present work and accuracy (2 516 steps, 5.51 per switch,
    // error 2.66e-7): the work of one run, rounded up; the error is the accuracy the
    // README's table states for this run.
    assert!(per_switch <= 5.52, "{per_switch} steps per switch");
    assert!(err <= 2.7e-7, "max state error {err:e}");
}
