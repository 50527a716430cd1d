//! A 200-point cycle branch (issue 12's target: under 1 s on one core): the Hopf-born
//! cycles of Fig. 7(b) (zeta_t = 0.01, Coulomb mu_o = 0.1, exact friction) from the Hopf
//! point, steps at most 0.005 in arclength, with the Floquet multipliers and the PD, NS,
//! LPC and GR test functions at every point (the Hopf location and the first cycles
//! included).
//!
//! The same branch of the full model (`kappa = 1e4`, `continue cycles --model full`), and
//! the full model's branch of the stator contact mode's Hopf point, started through
//! grazing, to `Omega = 1.3`.
//!
//! And the backward whirl's period doublings on Fig. 9's row `mu_o` = 0.26126 (rigid model,
//! exact friction, default parameters): the switch at the period-1 branch's first `PD` and
//! the doubled branch over `Omega` 0.25..0.15 (`continue backward-whirl --from-branch --at
//! PD`), and the cascade over 0.21..0.15 to depth 2 (`continue backward-whirl-cascade
//! --depth 2`).

use criterion::{criterion_group, criterion_main, Criterion};
use jeffcott::continuation::periodic::branch::{continue_cycles, start_at_hopf};
use jeffcott::continuation::periodic::full::{full_branch_from_hopf, FullCycles};
use jeffcott::continuation::periodic::hopf::locate_hopf;
use jeffcott::continuation::periodic::{CycleParam, OrbitOptions, RigidCycles};
use jeffcott::continuation::Settings;
use jeffcott::{FrictionLaw, Params};
use std::hint::black_box;

fn cycles(c: &mut Criterion) {
    let mut base = Params {
        zeta_t: 0.01,
        ..Params::default()
    };
    base.friction.law = FrictionLaw::Coulomb { mu_o: 0.1 };
    let sys = RigidCycles {
        base,
        param: CycleParam::Omega,
        opts: OrbitOptions::default(),
    };
    let set = Settings {
        ds: 0.005,
        ds_max: 0.005,
        max_points: 200,
        p_min: 2.0,
        p_max: 3.0,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let mut g = c.benchmark_group("cycles");
    g.sample_size(10);
    g.bench_function("fig7b_branch_200_points", |b| {
        b.iter(|| {
            let h = locate_hopf(&sys, 1.9, 2.3, 1e-12).unwrap();
            let start = start_at_hopf(&sys, &h, 0.05).unwrap();
            let br = continue_cycles(&sys, &start, &set).unwrap();
            assert_eq!(br.points.len(), 200);
            black_box(br)
        })
    });
    // The same branch in the full model (kappa = 1e4, default parameters otherwise), as
    // `continue cycles --model full` runs it: 200 points at the same steps (Newton, a
    // 42-state variational orbit per iteration), the Hopf point from the full model's
    // equilibrium branch.
    let full = FullCycles::new(base, CycleParam::Omega);
    g.bench_function("fig7b_full_model_branch_200_points", |b| {
        b.iter(|| {
            let br = full_branch_from_hopf(&full, 2.0653, &set).unwrap();
            assert_eq!(br.points.len(), 200);
            black_box(br)
        })
    });
    // The stator contact mode's cycles (`continue cycles --model full --mu-o 0.1
    // --from-hopf 1.0078 --range 1.0:1.3`, the CLI's settings): the start through grazing
    // (the fixed-amplitude cycles, `GR` located) and the branch to Omega = 1.3.
    let contact = Settings {
        p_min: 1.0,
        p_max: 1.3,
        ..jeffcott::options::ContinuationOptions::default()
            .cycle_settings()
            .unwrap()
    };
    g.bench_function("contact_mode_branch_through_grazing_to_1_3", |b| {
        b.iter(|| {
            let br = full_branch_from_hopf(&full, 1.0078, &contact).unwrap();
            assert!(br.fixed_amplitude > 0 && br.points.iter().any(|q| q.label == "GR"));
            black_box(br)
        })
    });
    // The grazing curve of Fig. 7(a)'s cycles over the Fig. 6 box (issue 12's target: a
    // two-parameter curve over the box in under 1 s on one core), its start included.
    let mut pa = Params {
        zeta_t: 0.0,
        ..Params::default()
    };
    pa.friction.law = FrictionLaw::Coulomb { mu_o: 0.35 };
    let bounds = jeffcott::continuation::codim2::ParamBox {
        omega: (0.5, 4.0),
        mu_o: (0.0, 1.0),
    };
    g.bench_function("fig6a_grazing_curve_full_box", |b| {
        b.iter(|| {
            use jeffcott::continuation::codim2::cycles::{
                cycle_curve_settings, run_cycle_curve, CycleCurveKind,
            };
            let cv = run_cycle_curve(
                pa,
                CycleCurveKind::Grazing,
                (1.4257, 0.35),
                bounds,
                &cycle_curve_settings(),
            )
            .unwrap();
            black_box(cv)
        })
    });
    // The PD and NS curves of Fig. 7(b)'s cycles over the Fig. 6 box (zeta_t = 0.01), from
    // the PD of the period-1 branch and the NS of the doubled orbit at mu_o = 0.1, and the
    // fold-of-cycles curve from the LPC at mu_o = 0.216 (its own mu_o), starts included.
    let mut pb = Params {
        zeta_t: 0.01,
        ..Params::default()
    };
    pb.friction.law = FrictionLaw::Coulomb { mu_o: 0.1 };
    let full = jeffcott::continuation::codim2::ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    };
    for (name, kind, from) in [
        (
            "fig7b_pd_curve_fig6_box",
            jeffcott::continuation::codim2::cycles::CycleCurveKind::PeriodDoubling,
            (2.2087, 0.1),
        ),
        (
            "fig7b_ns_curve_fig6_box",
            jeffcott::continuation::codim2::cycles::CycleCurveKind::NeimarkSacker,
            (2.7278, 0.1),
        ),
        (
            "fig6b_lpc_curve_fig6_box",
            jeffcott::continuation::codim2::cycles::CycleCurveKind::Fold,
            (3.82, 0.216),
        ),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                use jeffcott::continuation::codim2::cycles::{
                    cycle_curve_settings, run_cycle_curve,
                };
                let p = pb.with_mu_o(from.1);
                let cv = run_cycle_curve(p, kind, from, full, &cycle_curve_settings()).unwrap();
                black_box(cv)
            })
        });
    }
    g.finish();
}

fn backward_doublings(c: &mut Criterion) {
    use jeffcott::continuation::backward::branch::continue_backward;
    use jeffcott::continuation::backward::cascade::{backward_cascade, pd_of};
    use jeffcott::continuation::backward::doubling::continue_backward_at_pd;
    let mu = 0.26126262626262625;
    let mut base = Params::default().with_mu_o(mu);
    base.omega = 0.21;
    base.friction.sign = jeffcott::SignModel::Exact;
    let set = jeffcott::options::ContinuationOptions {
        max_points: Some(400),
        ..Default::default()
    }
    .cycle_settings()
    .unwrap();
    let b1 = continue_backward(&base, CycleParam::Omega, 0.21, 0.15, &set, 40).unwrap();
    let q = b1.points.iter().find(|q| q.label == "PD").unwrap();
    let pd = pd_of(&b1, q);
    let mut g = c.benchmark_group("backward_doublings");
    g.sample_size(10);
    g.bench_function("switch_at_pd_fig9_row", |b| {
        b.iter(|| {
            let d = continue_backward_at_pd(&pd, (0.25, 0.15), &set, 40).unwrap();
            black_box(d.points.len())
        })
    });
    g.bench_function("cascade_depth_2_fig9_row", |b| {
        b.iter(|| {
            let c = backward_cascade(&base, CycleParam::Omega, (0.21, 0.15), 2, &set, 16).unwrap();
            black_box(c.coexistence.len())
        })
    });
    g.finish();
}

criterion_group!(benches, cycles, backward_doublings);
criterion_main!(benches);
