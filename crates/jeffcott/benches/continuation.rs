//! Continuation: the Hopf curve of the forward whirl over the Fig. 6 box (Omega 0.5..4.8,
//! mu_o 0..1, zeta_t = 0.01, Coulomb, exact law) from the start (2.0653, 0.1),
//! continued both ways with the first Lyapunov coefficient at every point (the start's
//! search along the equilibrium branches included); and the equilibrium branch
//! (Omega 1..4.8 at mu_o = 0.1, eigenvalues and the LP/HB/LO tests at every point); the
//! full model's Hopf curve over the same box at kappa = 10^4 and 4e4. One
//! thread: the engine is sequential. Target (issue 12): a curve over the box under 1 s.

use criterion::{criterion_group, criterion_main, Criterion};
use jeffcott::continuation::codim2::{run_curve, CurveKind, ParamBox};
use jeffcott::continuation::equilibria::{equilibrium_branch, EqModel, EqParam};
use jeffcott::continuation::Settings;
use jeffcott::{Params, SignModel};
use std::hint::black_box;

fn params() -> Params {
    let mut p = Params {
        zeta_t: 0.01,
        omega: 2.0653,
        ..Params::default()
    }
    .with_mu_o(0.1);
    p.friction.sign = SignModel::Exact;
    p
}

fn continuation(c: &mut Criterion) {
    let mut g = c.benchmark_group("continuation");
    g.sample_size(10);
    let bounds = ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    };
    // The curve of `kind` from `from` over the box, its points counted.
    let curve = move |params: Params, model: EqModel, kind: CurveKind, from: (f64, f64)| {
        let c = run_curve(params, model, kind, from, bounds, &Settings::default()).unwrap();
        black_box(c.points.len())
    };
    g.bench_function("hopf_curve_fig6_box", |b| {
        b.iter(|| curve(params(), EqModel::Rigid, CurveKind::Hopf, (2.0653, 0.1)))
    });
    // The full model's Hopf curve (compliant stator) at two stiffnesses (docs/continuation.md).
    for (name, kappa) in [
        ("hopf_curve_fig6_box_full_kappa_1e4", 1e4),
        ("hopf_curve_fig6_box_full_kappa_4e4", 4e4),
    ] {
        let at = Params { kappa, ..params() };
        g.bench_function(name, |b| {
            b.iter(|| curve(at, EqModel::Full, CurveKind::Hopf, (2.0653, 0.1)))
        });
    }
    // The fold and lift-off curves over the same box, from the documented starts.
    for (name, kind, from) in [
        ("fold_curve_fig6_box", CurveKind::Fold, (4.0, 0.9)),
        ("lift_off_curve_fig6_box", CurveKind::LiftOff, (1.0, 0.1)),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| curve(params(), EqModel::Rigid, kind, from))
        });
    }
    g.bench_function("equilibrium_branch_omega_1_to_4.8", |b| {
        b.iter(|| {
            let br = equilibrium_branch(
                params(),
                EqModel::Rigid,
                EqParam::Omega,
                1.0,
                4.8,
                &Settings::default(),
            )
            .unwrap();
            black_box(br.points.len())
        })
    });
    g.finish();
}

criterion_group!(benches, continuation);
criterion_main!(benches);
