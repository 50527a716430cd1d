//! Probe of the grazing-sliding point `GS` of the backward-whirl branch at one `mu_o`
//! (docs/backward-whirl.md, "Below `GS`"): the branch from `OMEGA0` towards `OMEGA1`, `GS`
//! located on the slip cycle from its last point, and the slip cycle solved on the slip
//! field either side of it (`min v_rel`, its multipliers, the sliding side's limit, and
//! the Filippov flow's view of the same state).
//!
//! `cargo run --release -p jeffcott --example gs_probe -- MU_O OMEGA0 OMEGA1`
use jeffcott::continuation::backward::branch::continue_backward;
use jeffcott::continuation::backward::grazing::{grazing_info, slip_shooting, GrazingProblem};
use jeffcott::continuation::backward::shooting::{cycle_info, BackwardFlow};
use jeffcott::continuation::periodic::{newton_fixed_p, CycleParam, OrbitOptions};
use jeffcott::continuation::problem::SwapLast;
use jeffcott::continuation::Settings;
use jeffcott::stick_slip::Mode;
use jeffcott::Params;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mu: f64 = a[1].parse().unwrap();
    let w0: f64 = a[2].parse().unwrap();
    let w1: f64 = a[3].parse().unwrap();
    let base = Params::default().with_mu_o(mu);
    let set = Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 400,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    };
    let b = continue_backward(&base, CycleParam::Omega, w0, w1, &set, 40).unwrap();
    let last = b.points.last().unwrap();
    println!(
        "branch end {:?} at Omega {} sf {} modes {:?}",
        b.end, last.p, last.info.stick_fraction, last.info.modes
    );
    let mode = if last.info.modes.contains(&Mode::SlipNegative)
        && !last.info.modes.contains(&Mode::SlipPositive)
    {
        Mode::SlipNegative
    } else {
        Mode::SlipPositive
    };
    let gp = GrazingProblem {
        base,
        turns: b.turns,
        mode,
        opts: OrbitOptions::default(),
    };
    let mut v = last.u.clone();
    v.push(last.p);
    let (v, it) = newton_fixed_p(&SwapLast(&gp), &v, mu, 1e-10, 20).unwrap();
    let (u6, wg) = SwapLast::<GrazingProblem>::swap(&v, mu);
    let info = gp.info(&u6, wg).unwrap();
    println!("GS Omega {wg:.10} ({it} its) info {info:?}");
    for dw in [-1e-2, -1e-3, -1e-4, 1e-4, 1e-3, 1e-2, 3e-2] {
        let w = wg + dw;
        let sh = slip_shooting(
            &CycleParam::MuO.set(&base, mu),
            CycleParam::Omega,
            b.turns,
            mode,
        );
        match newton_fixed_p(&sh, &u6[..5], w, 1e-10, 20) {
            Ok((u, _)) => {
                let gi = grazing_info(&sh.0, &u, w).unwrap();
                let fl = BackwardFlow::new(base, CycleParam::Omega, b.turns, false);
                let fil = cycle_info(&fl, &u, w)
                    .map(|i| (i.motion, i.stick_fraction, i.floquet.max_modulus()));
                println!(
                    "  sl {:?} slipmult {:?}",
                    gi.sliding_multipliers, gi.floquet.multipliers
                );
                println!("  Omega {w:.6}: slip T {:.8} vmin {:.3e} rho_slip {:.6} rho_sl {:.6} Fn {:.4} mu_ratio {:.6}  filippov {:?}", u[4], gi.v_rel_min, gi.rho_slip, gi.rho_sliding, gi.f_n_min, gi.mu_ratio_at_min, fil);
            }
            Err(e) => println!("  Omega {w:.6}: {e}"),
        }
    }
}
