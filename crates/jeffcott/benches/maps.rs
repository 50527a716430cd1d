//! Cells per second of the Fig. 6 map (Coulomb, zeta_t = 0, Omega 0.5..4, mu_o 0..1) at
//! 400 x 400, with and without the limit-cycle decision. A full 400 x 400 sweep with the
//! decision takes minutes, so each benchmark times an evenly spaced subset of the 400 x 400
//! cells (every 10th cell per axis without the decision: 40 x 40; every 33rd with it:
//! 13 x 13) with the parallel sweep, and criterion reports elements (cells) per second;
//! the full map's time is the cell count over that rate.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use jeffcott::maps::torsion::{torsion_cell, TorsionOptions};
use jeffcott::maps::{sweep, Grid, GridAxis, MapBase};
use jeffcott::Params;
use std::hint::black_box;

fn subset(stride: usize) -> Grid {
    let full_w = GridAxis::new(0.5, 4.0, 400).unwrap();
    let full_m = GridAxis::new(0.0, 1.0, 400).unwrap();
    let n = 400usize.div_ceil(stride);
    let last = (n - 1) * stride;
    Grid {
        omega: GridAxis::new(full_w.value(0), full_w.value(last), n).unwrap(),
        mu_o: GridAxis::new(full_m.value(0), full_m.value(last), n).unwrap(),
    }
}

fn fig6(c: &mut Criterion) {
    let base = MapBase::new(Params {
        zeta_t: 0.0,
        // The regularised law, stated (the default is exact; `base_exact` below).
        ..Params::default().with_sign(jeffcott::SignModel::Regularised { delta_f: 1e8 })
    });
    let mut g = c.benchmark_group("fig6_400x400_subset");
    g.sample_size(10);
    for (name, stride, lc) in [("no_limit_cycles", 10, false), ("limit_cycles", 33, true)] {
        let grid = subset(stride);
        let opt = TorsionOptions {
            limit_cycles: lc,
            ..TorsionOptions::default()
        };
        g.throughput(Throughput::Elements(grid.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(sweep(
                    &grid,
                    |w, m| torsion_cell(&base, w, m, &opt).ok(),
                    || {},
                ))
            })
        });
    }
    // The decision as `jeffcott map` / `figures` make it: exact set-valued friction.
    let mut pe = base.params;
    pe.friction.sign = jeffcott::SignModel::Exact;
    let base_exact = MapBase::new(pe);
    let grid = subset(33);
    g.throughput(Throughput::Elements(grid.len() as u64));
    // The growth in closed form (the default) and integrated (`--lc-literal-start`).
    for (name, manifold_start) in [
        ("limit_cycles_exact", true),
        ("limit_cycles_exact_literal_start", false),
    ] {
        let mut opt = TorsionOptions::default();
        opt.cycle.manifold_start = manifold_start;
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(sweep(
                    &grid,
                    |w, m| torsion_cell(&base_exact, w, m, &opt).ok(),
                    || {},
                ))
            })
        });
    }
    g.finish();
}

/// The continuation's row plans of Fig. 6(b) (Coulomb, zeta_t = 0.01, exact friction) on
/// 400 Omega nodes, for 8 of the 400 mu_o rows (every 50th): the cost of deciding a map's
/// Hopf cells by continuation per row (`maps::torsion_continuation::row_plans`); a
/// 400 x 400 map computes 400 such rows.
fn fig6b_plans(c: &mut Criterion) {
    use jeffcott::maps::torsion_continuation::row_plans;
    let base = MapBase::new(Params {
        zeta_t: 0.01,
        ..Params::default().with_sign(jeffcott::SignModel::Exact)
    });
    let full_m = GridAxis::new(0.0, 1.0, 400).unwrap();
    let grid = Grid {
        omega: GridAxis::new(0.5, 4.0, 400).unwrap(),
        mu_o: GridAxis::new(full_m.value(0), full_m.value(350), 8).unwrap(),
    };
    let mut g = c.benchmark_group("fig6b_continuation_rows");
    g.sample_size(10);
    g.throughput(Throughput::Elements(grid.mu_o.n as u64));
    g.bench_function("row_plans_8_rows", |b| {
        b.iter(|| black_box(row_plans(&base, &grid)))
    });
    g.finish();
}

criterion_group!(benches, fig6, fig6b_plans);
criterion_main!(benches);
