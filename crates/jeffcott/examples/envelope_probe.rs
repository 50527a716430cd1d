//! Prototype (issue 18, docs/maps.md "Projective jumps along the envelope: tried and not
//! kept"): projective jumps along the envelope of a lift-off transient, and the probes that
//! found the period-2 orbit coexisting with lift-off in Fig. 6(a)'s lower right
//! ("Coexistence along the columns"). Fig. 6(a)'s parameters (exact friction, zeta_t 0).
//!
//! - `envelope_probe N STRIDE [N_IN] [TOL]`: for every `STRIDE`-th Hopf-unstable cell of
//!   the block Omega 2..4, mu_o 0.01..0.23 of the `N x N` grid (Omega 0.5..4, mu_o 0..1),
//!   the map's transient (`hopf_outcome`) against the same orbit advanced by runs of
//!   `N_IN` integrated periods (default 4), each followed by a jump of `K` periods along
//!   the Poincare section's sequence (cubic extrapolation in the period index through the
//!   last four section points, `K <= 64` the largest with |cubic - quadratic| <= `TOL`,
//!   default 1e-6, in the state), while the orbit is in slip, its `F_n` above half the
//!   equilibrium's and its growth per period above a quarter of the linear one; then
//!   integrated to lift-off or the cap (no cycle detection: a cycle runs to the cap). One
//!   line per cell: Omega, mu_o, both outcomes, both end times, periods integrated by
//!   each, jumps, periods jumped, both CPU times; totals on stderr. `EP_TRACE=1` prints
//!   the section points of the jumped runs.
//! - `envelope_probe cell OMEGA MU_O RTOL`: the map's transient at one cell.
//! - `envelope_probe floquet OMEGA MU_O G THETA DG DTHETA [PARAM LO HI]`: from the rigid
//!   state at tau = 0, 60 time units, then the cycle through the last section point by
//!   Newton (shooting with saltation), its multipliers and `F_n` minimum; with `PARAM`
//!   (`omega` or `mu-o`) its branch continued both ways over `[LO, HI]`.
//!
//! `cargo run --release -p jeffcott --example envelope_probe -- ARGS`
use jeffcott::maps::limit_cycle::{hopf_outcome, CycleOutcome, CycleSettings};
use jeffcott::maps::torsion::{torsion_cell, TorsionOptions, TorsionRegion};
use jeffcott::maps::unstable_manifold::UnstableManifold;
use jeffcott::maps::{GridAxis, MapBase};
use jeffcott::model::RigidContactModel;
use jeffcott::ode::{Direction, Event, OutputTimes, Sample};
use jeffcott::stick_slip::{self, End, ExactOptions};
use jeffcott::{Params, SignModel};
use std::time::Instant;

/// Lagrange extrapolation through `pts[len-1-q..]` (consecutive indices) to `K` past the last.
fn extrap(pts: &[[f64; 4]], q: usize, kk: f64) -> [f64; 4] {
    let last = pts.len() - 1;
    let mut out = [0.0; 4];
    for i in 0..=q {
        let xi = -(i as f64);
        let mut l = 1.0;
        for j in 0..=q {
            if j != i {
                let xj = -(j as f64);
                l *= (kk - xj) / (xi - xj);
            }
        }
        for c in 0..4 {
            out[c] += l * pts[last - i][c];
        }
    }
    out
}

struct Run {
    lift_off: bool,
    t_end: f64,
    periods: usize,
    jumps: usize,
    jumped: f64,
    secs: f64,
}

#[allow(clippy::too_many_arguments)]
fn projective(
    p: &Params,
    um: &UnstableManifold,
    eq: (f64, f64),
    f_n_eq: f64,
    re: f64,
    im: f64,
    t_cap: f64,
    n_in: usize,
    tol: f64,
) -> Run {
    let t0 = Instant::now();
    let s = um.start(&[1e-4, 1e-4, 0.0, 0.0], 1e-4).expect("start");
    let model = RigidContactModel::new(*p).unwrap();
    let omega = p.omega;
    let per = std::f64::consts::TAU / im;
    let ln_rho = per * re;
    let mut o = ExactOptions::default();
    o.ode.rtol = 1e-9;
    o.ode.atol = 1e-12;
    if s.t >= t_cap {
        return Run {
            lift_off: false,
            t_end: t_cap,
            periods: 0,
            jumps: 0,
            jumped: 0.0,
            secs: 0.0,
        };
    }
    let (mut t, mut y) = (s.t, s.y.to_vec());
    let (mut periods, mut jumps, mut jumped) = (0usize, 0usize, 0.0);
    let mut jumping = true;
    loop {
        let span = if jumping {
            (n_in as f64 + 0.5) * per
        } else {
            20.0 * per
        };
        let t1 = (t + span).min(t_cap);
        if t1 <= t {
            return Run {
                lift_off: false,
                t_end: t,
                periods,
                jumps,
                jumped,
                secs: t0.elapsed().as_secs_f64(),
            };
        }
        let ev = [Event::new(
            "section",
            Direction::Falling,
            move |_, y: &[f64]| y[2] - omega,
        )];
        let mut fmin = f64::INFINITY;
        let mut obs = |smp: Sample<'_>| {
            if smp.event.is_none() {
                fmin = fmin.min(stick_slip::observables(&model, smp.t, smp.y).f_n);
            }
        };
        let sol = stick_slip::integrate_observed(
            &model,
            t,
            &y,
            t1,
            &o,
            &OutputTimes::Steps,
            &ev,
            &mut obs,
        )
        .unwrap();
        periods += sol.events.len();
        if std::env::var("EP_TRACE").is_ok() {
            for e in &sol.events {
                println!(
                    "trace {:?} {:.6e} {:.6e} {:.6e} sw {} fmin {:.4e} y {:?}",
                    e.t,
                    e.y[0] - omega * e.t - eq.0,
                    e.y[1] - eq.1,
                    e.y[3],
                    sol.switches,
                    fmin,
                    e.y
                );
            }
        }
        if sol.end == End::LiftOff {
            return Run {
                lift_off: true,
                t_end: sol.t_final,
                periods,
                jumps,
                jumped,
                secs: t0.elapsed().as_secs_f64(),
            };
        }
        if sol.t_final >= t_cap {
            return Run {
                lift_off: false,
                t_end: sol.t_final,
                periods,
                jumps,
                jumped,
                secs: t0.elapsed().as_secs_f64(),
            };
        }
        let pts: Vec<[f64; 4]> = sol
            .events
            .iter()
            .map(|e| [e.t, e.y[0] - omega * e.t, e.y[1], e.y[3]])
            .collect();
        let ok = jumping && sol.switches == 0 && fmin > 0.5 * f_n_eq && pts.len() >= 4 && {
            let a = |k: usize| {
                (pts[k][1] - eq.0)
                    .abs()
                    .max((pts[k][2] - eq.1).abs())
                    .max(pts[k][3].abs())
            };
            let n = pts.len();
            let g = (a(n - 1) / a(n - 2)).ln();
            g > 0.25 * ln_rho
        };
        if !ok {
            jumping = false;
            t = sol.t_final;
            y = sol.y_final.clone();
            continue;
        }
        // The largest K with |cubic - quadratic| <= tol (state components), K <= 64.
        let mut best = 0usize;
        for kk in 1..=64usize {
            let e3 = extrap(&pts, 3, kk as f64);
            let e2 = extrap(&pts, 2, kk as f64);
            let err = (1..4).map(|c| (e3[c] - e2[c]).abs()).fold(0.0, f64::max);
            if err > tol {
                break;
            }
            best = kk;
        }
        let last = pts[pts.len() - 1];
        let (tl, yl) = (last[0], sol.events.last().unwrap().y.clone());
        if best == 0 {
            t = tl;
            y = yl;
            continue;
        }
        let e = extrap(&pts, 3, best as f64);
        t = e[0];
        y = vec![e[1] + omega * e[0], e[2], omega, e[3]];
        jumps += 1;
        jumped += best as f64;
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a[1] == "floquet" {
        // `floquet OMEGA MU_O G THETA DG DTHETA`: from the rigid state at tau = 0, 60 time
        // units of transient, then the cycle through the last section point by Newton
        // (shooting, saltation), its Floquet multipliers and F_n minimum.
        use jeffcott::continuation::periodic::{
            cycle_info, newton_fixed_p, CycleParam, OrbitOptions, RigidCycles, Shooting,
        };
        let f = |i: usize| a[i].parse::<f64>().unwrap();
        let (w, m) = (f(2), f(3));
        let mut p = Params::default().with_sign(SignModel::Exact);
        p.zeta_t = 0.0;
        let pp = MapBase::new(p).at(w, m);
        let model = RigidContactModel::new(pp).unwrap();
        let ev = [Event::new(
            "section",
            Direction::Falling,
            move |_, y: &[f64]| y[2] - w,
        )];
        let mut o = ExactOptions::default();
        o.ode.rtol = 1e-11;
        o.ode.atol = 1e-13;
        let y0 = [f(4), f(5), f(6), f(7)];
        let sol =
            stick_slip::integrate(&model, 0.0, &y0, 60.0, &o, &OutputTimes::None, &ev).unwrap();
        let n = sol.events.len();
        let (e1, e2) = (&sol.events[n - 2], &sol.events[n - 1]);
        let psi = w * e1.t - e1.y[0] + e1.y[1];
        let u0 = [psi, e1.y[1], e1.y[2], e1.y[3], e2.t - e1.t];
        let sys = RigidCycles {
            base: pp,
            param: CycleParam::MuO,
            opts: OrbitOptions::default(),
        };
        let prob = Shooting(sys.clone());
        let (u, it) = newton_fixed_p(&prob, &u0, m, 1e-11, 30).unwrap();
        let info = cycle_info(&sys, &u, m).unwrap();
        println!(
            "u0 {u0:?}\nu  {u:?} ({it} Newton iterations)\n{info:#?}\nmax modulus {}",
            info.floquet.max_modulus()
        );
        if a.len() > 8 {
            // `... PARAM LO HI`: continue the cycle in `omega` or `mu-o` both ways.
            use jeffcott::continuation::arclength::{Settings, Start};
            use jeffcott::continuation::periodic::branch::continue_cycles;
            let param = if a[8] == "omega" {
                CycleParam::Omega
            } else {
                CycleParam::MuO
            };
            let p0 = if a[8] == "omega" { w } else { m };
            let sys = RigidCycles {
                base: pp,
                param,
                opts: OrbitOptions::default(),
            };
            for dir in [-1.0, 1.0] {
                let set = Settings {
                    ds: 0.02,
                    ds_max: 0.1,
                    max_points: 300,
                    newton_tol: 1e-9,
                    step_tol: 1e-9,
                    p_min: f(9),
                    p_max: f(10),
                    direction: dir,
                    ..Settings::default()
                };
                let st = Start {
                    u: u.clone(),
                    p: p0,
                    tangent: None,
                };
                match continue_cycles(&sys, &st, &set) {
                    Ok(b) => {
                        for q in &b.points {
                            println!(
                                "{dir} {:.6} T {:.6} fmin {:.4e} maxmod {:.6} sw {} {}",
                                q.p,
                                q.info.period,
                                q.info.f_n_min,
                                q.info.floquet.max_modulus(),
                                q.info.switches,
                                q.label
                            );
                        }
                        println!("{dir} end {:?}", b.end);
                    }
                    Err(e) => println!("{dir} error {e}"),
                }
            }
        }
        return;
    }
    if a[1] == "cell" {
        // `cell OMEGA MU_O RTOL`: the map's transient at one cell and tolerance.
        let f = |i: usize| a[i].parse::<f64>().unwrap();
        let mut p = Params::default().with_sign(SignModel::Exact);
        p.zeta_t = 0.0;
        let b = MapBase::new(p);
        let opt = TorsionOptions {
            limit_cycles: false,
            compliant: false,
            ..TorsionOptions::default()
        };
        let c = torsion_cell(&b, f(2), f(3), &opt).unwrap();
        let r = c.primary_root().unwrap();
        let cs = CycleSettings {
            rtol: f(4),
            ..CycleSettings::default()
        };
        let h = hopf_outcome(&b.at(f(2), f(3)), &r.whirl, &r.eig, &cs).unwrap();
        println!("{h:?}");
        return;
    }
    let n: usize = a[1].parse().unwrap();
    let stride: usize = a[2].parse().unwrap();
    let n_in: usize = a.get(3).map_or(4, |s| s.parse().unwrap());
    let tol: f64 = a.get(4).map_or(1e-6, |s| s.parse().unwrap());
    let mut p = Params::default().with_sign(SignModel::Exact);
    p.zeta_t = 0.0;
    let b = MapBase::new(p);
    let omega = GridAxis::new(0.5, 4.0, n).unwrap();
    let mu = GridAxis::new(0.0, 1.0, n).unwrap();
    let opt = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let cs = CycleSettings::default();
    let mut k = 0;
    let (mut s_plain, mut s_proj, mut p_plain, mut p_proj, mut same, mut cells) =
        (0.0, 0.0, 0usize, 0usize, 0usize, 0usize);
    for j in 0..n {
        for i in 0..n {
            let (w, m) = (omega.value(i), mu.value(j));
            if !(2.0..=4.0).contains(&w) || !(0.01..=0.23).contains(&m) {
                continue;
            }
            let c = torsion_cell(&b, w, m, &opt).unwrap();
            if c.region != TorsionRegion::Hopf {
                continue;
            }
            k += 1;
            if k % stride != 0 {
                continue;
            }
            let r = c.primary_root().unwrap();
            let pp = b.at(w, m);
            let Some(um) = UnstableManifold::new(&pp, &r.whirl, &r.eig) else {
                continue;
            };
            let t0 = Instant::now();
            let h = hopf_outcome(&pp, &r.whirl, &r.eig, &cs).unwrap();
            let secs = t0.elapsed().as_secs_f64();
            let t_cap = cs.t_cap(r.eig.max_re());
            let pr = projective(
                &pp,
                &um,
                (r.whirl.gamma_o, r.whirl.theta_o),
                r.whirl.f_n,
                r.eig.max_re(),
                r.eig.leading_im(),
                t_cap,
                n_in,
                tol,
            );
            let lo = h.outcome == CycleOutcome::LiftOff;
            println!(
                "{w:.6} {m:.6} {} {} {:.4} {:.4} {} {} {} {:.0} {:.2e} {:.2e}",
                if lo { "lift-off" } else { "cycle" },
                if pr.lift_off { "lift-off" } else { "cycle" },
                h.t_end,
                pr.t_end,
                h.maxima,
                pr.periods,
                pr.jumps,
                pr.jumped,
                secs,
                pr.secs
            );
            cells += 1;
            same += (lo == pr.lift_off) as usize;
            s_plain += secs;
            s_proj += pr.secs;
            p_plain += h.maxima;
            p_proj += pr.periods;
        }
    }
    eprintln!("{cells} cells, same fate {same}; periods integrated {p_plain} -> {p_proj}; CPU {s_plain:.2} -> {s_proj:.2} s");
}
