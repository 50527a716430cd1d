use jeffcott::continuation::backward::shooting::solve_cycle_at;
use jeffcott::continuation::periodic::orbit::OrbitOptions;
use jeffcott::dynamics::backward::rolling_start;
use jeffcott::map::map_base;
use jeffcott::model::RigidContactModel;
use jeffcott::ode::{Method, Options};
use jeffcott::stick_slip::ExactOptions;
use jeffcott::{Params, SignModel};
use std::time::Instant;

fn ret(
    model: &RigidContactModel,
    z: &[f64; 4],
    opts: &ExactOptions,
) -> ([f64; 4], f64, bool, u64, bool) {
    use jeffcott::ode::{Direction, Event, EventAction, OutputTimes};
    use jeffcott::stick_slip::{self, End, Mode};
    use jeffcott::ContactModel;
    use std::f64::consts::TAU;
    let omega = model.params().omega;
    let psi0 = z[0];
    let target = TAU * ((psi0 / TAU + 1e-6).floor() + 1.0);
    let y0 = [z[1] - psi0, z[1], z[2], z[3]];
    let section = Event::new("drive-phase", Direction::Rising, move |t, y: &[f64]| {
        omega * t - y[0] + y[1] - target
    })
    .with_action(EventAction::Stop);
    let sol = stick_slip::integrate(model, 0.0, &y0, 200.0, opts, &OutputTimes::None, &[section])
        .unwrap();
    let y = &sol.y_final;
    let psi = omega * sol.t_final - y[0] + y[1] - target;
    (
        [psi, y[1], y[2], y[3]],
        sol.t_final,
        matches!(sol.end, End::Event(_)),
        sol.stats.steps,
        sol.modes.iter().all(|iv| iv.mode == Mode::Stick),
    )
}
fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let mut params = Params::default();
    params.friction.sign = SignModel::Exact;
    let base = map_base(params, None);
    let p = base.at(a[0], a[1]);
    let model = RigidContactModel::new(p).unwrap();
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-8,
            atol: 1e-10,
            ..Options::default()
        },
        method: Method::Dop853,
        ..ExactOptions::default()
    };
    let mut z = rolling_start(&p);
    let nret = a.get(2).copied().unwrap_or(2.0) as usize;
    let mut dt = 0.0;
    for k in 0..nret {
        let r = ret(&model, &z, &opts);
        println!(
            "return {k}: {:?} dt {} section {} stick {} steps {}",
            r.0, r.1, r.2, r.4, r.3
        );
        z = r.0;
        dt = r.1;
        if !r.2 {
            break;
        }
    }
    let mut oo = OrbitOptions::default();
    oo.ode.rtol = 1e-8;
    oo.ode.atol = 1e-10;
    {
        use jeffcott::continuation::periodic::field::RigidField;
        use jeffcott::continuation::periodic::orbit::integrate_orbit_any_start;
        use jeffcott::dynamics::frame::PsiFrame;
        use jeffcott::stick_slip::initial_mode;
        let field = RigidField::new(p).unwrap();
        let mut zz = z;
        zz[2] = field.rolling(zz[3]);
        for tt in [dt, dt * 1.001, dt * 1.01] {
            let end = integrate_orbit_any_start(&field, &zz, tt, false, &oo).unwrap();
            let mut ze = end.z;
            ze[0] -= std::f64::consts::TAU;
            println!(
                "orbit end {:?} start {:?} end {:?} switches {:?} v_rel {} init {:?}",
                ze,
                end.mode_start,
                end.mode_end,
                end.switches.iter().map(|s| (s.t, s.to)).collect::<Vec<_>>(),
                field.v_rel(&ze),
                initial_mode(field.model(), 0.0, &PsiFrame::to_model(&ze))
            );
        }
    }
    let t0 = Instant::now();
    let r = solve_cycle_at(&p, &z, dt, 1, &oo, 1e-7);
    if let Ok((c, _)) = &r {
        let mut y = [0.0, c.u[1], c.u[2], c.u[3]];
        for k in 0..3 {
            let rr = ret(&model, &y, &opts);
            println!(
                "image {k}: {:?} dt {} (T {}) stick {}",
                rr.0, rr.1, c.u[4], rr.4
            );
            y = rr.0;
            let t1 = Instant::now();
            let r2 = solve_cycle_at(&p, &y, rr.1, 1, &oo, 1e-7);
            println!(
                "  newton from image {:.3} ms: {:?}",
                t1.elapsed().as_secs_f64() * 1e3,
                r2.as_ref()
                    .map(|(c, _)| (
                        c.iterations,
                        c.u.clone(),
                        c.info.f_n_min,
                        c.info.floquet.max_modulus(),
                        c.info.modes.clone()
                    ))
                    .map_err(|e| e.to_string())
            );
        }
    }
    println!(
        "newton {:.3} ms: {:?}",
        t0.elapsed().as_secs_f64() * 1e3,
        r.as_ref()
            .map(|(c, _)| (
                c.iterations,
                c.u.clone(),
                c.info.f_n_min,
                c.info.floquet.max_modulus(),
                c.info.modes.clone()
            ))
            .map_err(|e| e.to_string())
    );
}
