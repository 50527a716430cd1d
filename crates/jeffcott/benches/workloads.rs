//! Named workloads of the core-model issue, timed with criterion; steps and right-hand-side
//! evaluations are printed beside the times (they do not vary between runs).
//!
//! - W1: full model, Coulomb, delta_f = 1e8, mu_o = 0.6, Omega = 2, state
//!   (1.001, 0, 0, 0, -20, 0), tau in [0, 200], rtol 1e-8, atol 1e-10.
//! - W2: rigid model, Coulomb, delta_f = 1e8, zeta_t = 0.01, Omega = 0.66, mu_o = 0.054,
//!   state (0, 0, -6.6, 0), same span and tolerances.
//! - W2 regularised with the BDF and with Rodas5P (the method `auto` picks on the rigid
//!   model: faster than the BDF there).
//! - W1 at delta_f = 1e3 with DOP853 (the non-stiff path on the same motion).
//! - W1 and W2 with the exact set-valued friction (`stick_slip`, DOP853 per mode segment),
//!   at the same tolerances, and W2 exact at rtol 1e-5 (still about 100 times closer to the
//!   Filippov solution than the regularised run at delta_f = 1e8; see the README).

use criterion::{criterion_group, criterion_main, Criterion};
use jeffcott::simulate::{simulate, MethodChoice, ModelKind, SimulationSpec};
use jeffcott::{Params, SignModel};
use std::hint::black_box;

fn w1(delta_f: f64, method: MethodChoice) -> SimulationSpec {
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Regularised { delta_f };
    let mut s = SimulationSpec::new(ModelKind::Full, p, vec![1.001, 0.0, 0.0, 0.0, -20.0, 0.0]);
    s.method = method;
    s
}

fn w1_exact() -> SimulationSpec {
    let mut s = w1(1e8, MethodChoice::Auto);
    s.params.friction.sign = SignModel::Exact;
    s
}

fn w2() -> SimulationSpec {
    // W2 is the regularised workload (stated: the default is exact; `w2_exact` below).
    let mut p = Params::default()
        .with_mu_o(0.054)
        .with_sign(SignModel::Regularised { delta_f: 1e8 });
    p.omega = 0.66;
    p.zeta_t = 0.01;
    SimulationSpec::new(ModelKind::Rigid, p, vec![0.0, 0.0, -6.6, 0.0])
}

fn w2_with(method: MethodChoice) -> SimulationSpec {
    let mut s = w2();
    s.method = method;
    s
}

fn w2_exact(rtol: f64) -> SimulationSpec {
    let mut s = w2();
    s.params.friction.sign = SignModel::Exact;
    s.rtol = rtol;
    s.atol = rtol * 1e-2;
    s
}

fn report(name: &str, spec: &SimulationSpec) {
    match simulate(spec) {
        Ok(s) => eprintln!(
            "{name}: method {:?}, motion {}, steps {}, rejected {}, rhs_evals {}, jac_evals {}, lu {}, mode switches {}",
            s.method,
            s.motion.name(),
            s.solver.steps,
            s.solver.rejected,
            s.solver.rhs_evals,
            s.solver.jac_evals,
            s.solver.lu_decomps,
            s.mode_switches
        ),
        Err(e) => eprintln!("{name}: failed: {e}"),
    }
}

fn bench(c: &mut Criterion) {
    let cases = [
        (
            "W1 full coulomb delta_f=1e8 (auto: bdf)",
            w1(1e8, MethodChoice::Auto),
        ),
        (
            "W2 rigid coulomb delta_f=1e8 (bdf)",
            w2_with(MethodChoice::Bdf),
        ),
        ("W2 rigid coulomb delta_f=1e8 (auto: rodas)", w2()),
        (
            "W1 full coulomb delta_f=1e3 (dop853)",
            w1(1e3, MethodChoice::Dop853),
        ),
        ("W1 full coulomb exact (dop853 per mode)", w1_exact()),
        ("W2 rigid coulomb exact (dop853 per mode)", w2_exact(1e-8)),
        (
            "W2 rigid coulomb exact rtol=1e-5 (dop853 per mode)",
            w2_exact(1e-5),
        ),
    ];
    let mut g = c.benchmark_group("workloads");
    g.sample_size(10);
    for (name, spec) in &cases {
        report(name, spec);
        g.bench_function(*name, |b| {
            b.iter(|| simulate(black_box(spec)).map(|s| s.solver.steps))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
