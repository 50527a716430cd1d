use jeffcott::continuation::arclength::Settings;
use jeffcott::continuation::backward::branch::continue_backward;
use jeffcott::continuation::periodic::CycleParam;
use jeffcott::Params;

fn exact(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default().with_mu_o(mu_o);
    p.omega = omega;
    p.friction.sign = jeffcott::SignModel::Exact;
    p
}

#[test]
fn diag_branch() {
    let p = exact(2.0, 0.1);
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 250,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = continue_backward(&p, CycleParam::Omega, 2.0, 0.2, &set, 40).unwrap();
    println!("pieces {:?} end {:?}", b.pieces, b.end);
    for (k, q) in b.points.iter().enumerate() {
        if k >= 165 || !q.label.is_empty() {
            let flow = jeffcott::continuation::backward::BackwardFlow::new(
                b.base,
                b.param,
                b.turns,
                q.stick_start,
            );
            let mut x = q.u.clone();
            x.push(q.p);
            let t = jeffcott::continuation::arclength::null_tangent(
                &jeffcott::continuation::periodic::shooting::Shooting(flow),
                &x,
                -1.0,
            )
            .map(|t| t[5])
            .unwrap_or(f64::NAN);
            print!("tp {t:+.5} ");
            {
                let fl = jeffcott::continuation::backward::BackwardFlow::new(
                    b.base,
                    b.param,
                    b.turns,
                    q.stick_start,
                );
                let e = fl.orbit(q.p, &q.u[..4], q.u[4], false).unwrap();
                let f = fl.field(q.p).unwrap();
                print!(
                    "vrel_end {:+.3e} u2-roll {:+.3e} end {:?} sw {:?} ",
                    f.v_rel(&e.z),
                    q.u[2] - f.rolling(q.u[3]),
                    e.mode_end,
                    e.switches.iter().map(|s| s.t).collect::<Vec<_>>()
                );
            }
            let m: Vec<&str> = q.info.modes.iter().map(|m| m.name()).collect();
            println!(
                "{k:3} p {:.8} {:4} {:?} ss {} sf {:.5} fn {:.4} rho {:.5} T {:.6} st {} {:?}",
                q.p,
                q.label,
                q.info.motion,
                q.info.ss_test(),
                q.info.stick_fraction,
                q.info.f_n_min,
                q.info.floquet.max_modulus(),
                q.info.period,
                q.stick_start,
                m
            );
        }
    }
}

#[test]
fn diag_curves() {
    use jeffcott::continuation::backward::curves::{backward_curves, boundary_settings, CurveBox};
    let bounds = CurveBox {
        omega: (0.1, 2.0),
        mu_o: (0.01, 0.3),
    };
    let c = backward_curves(&exact(1.0, 0.1), bounds, &boundary_settings());
    println!("failures {:?}", c.failures);
    for run in &c.curves {
        println!("{:?} n {} ends {:?}", run.curve, run.points.len(), run.ends);
        for (k, q) in run.points.iter().enumerate() {
            if run.curve == jeffcott::continuation::backward::curves::BoundaryCurve::LiftOff
                && (k % 5 == 0 || !q.label.is_empty() || k + 1 == run.points.len())
            {
                println!(
                    "  {k} w {:.5} mu {:.5} {:5} fn {:.4} sf {:.4} st {}",
                    q.omega, q.mu_o, q.label, q.f_n_min, q.stick_fraction, q.stick_start
                );
            }
        }
    }
    for mu in [0.05, 0.1, 0.15, 0.25] {
        println!(
            "omega_at lift-off {mu}: {:?}",
            c.omega_at(
                jeffcott::continuation::backward::curves::BoundaryCurve::LiftOff,
                mu
            )
        );
    }
}

#[test]
fn diag_regions() {
    use jeffcott::dynamics::backward::{backward_cycle, BackwardSettings};
    for (w, mu) in [
        (0.33261, 0.1),
        (0.21555, 0.21681),
        (0.25686, 0.15),
        (0.20326, 0.25),
        (0.41325, 0.07083),
    ] {
        for dw in [-0.01, -0.002, 0.002, 0.01] {
            let c = backward_cycle(&exact(w + dw, mu), &BackwardSettings::default());
            println!(
                "w {:.5} mu {mu} dw {dw}: {:?} {:?}",
                w + dw,
                c.region,
                c.shooting.as_ref().map(|s| s.period)
            );
        }
    }
}

#[test]
fn diag_eq28() {
    use jeffcott::maps::backward_whirl::{omega_stick, BarthaMass};
    let p = Params::default();
    for mu in [0.05, 0.063, 0.07, 0.1, 0.15, 0.25, 0.3] {
        println!(
            "eq28 {mu}: {:.4}",
            omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, mu)
        );
    }
}
