//! The full model's cycles (`continuation::periodic::full`), each number checked against
//! something that could prove it wrong: the equilibrium's eigenvalues at the Hopf point,
//! finite differences of the flow map through a lift-off and a touch-down, the library's
//! own simulator of the full model in the inertial frame (`stick_slip::integrate`), and the
//! rigid model's branch as `kappa` grows.

use jeffcott::continuation::arclength::EndReason;
use jeffcott::continuation::equilibria::{equilibrium_branch, EqModel, EqParam};
use jeffcott::continuation::periodic::branch::{
    continue_cycles, continue_cycles_to_hopf, start_at_hopf, CycleBranch, CyclePoint, CycleSystem,
};
use jeffcott::continuation::periodic::full::{
    full_branch_from_hopf, integrate_full_orbit, nearest_full_hopf, rephase, start_at_full_pd,
    FullCycles, FullPhase,
};
use jeffcott::continuation::periodic::full_field::{radius, FullField};
use jeffcott::continuation::periodic::hopf::nearest_hopf;
use jeffcott::continuation::periodic::{newton_fixed_p, CycleInfo, Shooting};
use jeffcott::continuation::periodic::{CycleParam, OrbitOptions, RigidCycles};
use jeffcott::continuation::Settings;
use jeffcott::model::FullModel;
use jeffcott::ode::{Options, OutputTimes};
use jeffcott::options::ContinuationOptions;
use jeffcott::stick_slip::{integrate, ExactOptions, Mode};
use jeffcott::Params;

/// README's cycle example: `--zeta-t 0.01 --mu-o 0.1 --param omega --from-hopf 2.0653`.
fn params(kappa: f64) -> Params {
    let mut p = Params::default().with_mu_o(0.1);
    p.zeta_t = 0.01;
    p.omega = 2.0653;
    p.kappa = kappa;
    p
}

/// The settings of `jeffcott continue cycles` over `2.0653..to`.
fn settings(to: f64) -> Settings {
    Settings {
        p_min: 2.0653,
        p_max: to,
        direction: 1.0,
        ..ContinuationOptions::default().cycle_settings().unwrap()
    }
}

fn full(kappa: f64) -> FullCycles {
    FullCycles::new(params(kappa), CycleParam::Omega)
}

fn first(b: &CycleBranch, label: &str) -> Option<f64> {
    b.points.iter().find(|q| q.label == label).map(|q| q.p)
}

/// docs/continuation-cycles.md contains `want` (runs of white space as one space).
fn docs_say(want: &str) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation-cycles.md");
    let text = std::fs::read_to_string(path).unwrap();
    let flat = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat(&text).contains(&flat(want)),
        "docs/continuation-cycles.md should contain `{want}`"
    );
}

/// The rotating frame's state at time `t` as the inertial state of `FullModel`
/// (`x + i y = (u + i v) e^{i Omega t}`, velocities with the frame's rotation).
fn inertial(z: &[f64], omega: f64, t: f64) -> [f64; 6] {
    let (s, c) = (omega * t).sin_cos();
    let (du, dv) = (z[3] - omega * z[1], z[4] + omega * z[0]);
    [
        c * z[0] - s * z[1],
        s * z[0] + c * z[1],
        z[2],
        c * du - s * dv,
        s * du + c * dv,
        z[5],
    ]
}

/// What the library's simulator of the full model (inertial frame, exact friction, its own
/// contact events) makes of one period of a cycle from the branch.
struct Simulated {
    /// The largest state difference between the end and the start rotated by `Omega T`.
    closure: f64,
    /// Time in contact (not in its `Free` mode) over the period.
    contact_fraction: f64,
    /// Changes between `Free` and a contact mode.
    crossings: usize,
}

/// One period of the cycle `u` at `p` by the simulator.
fn simulate_period(sys: &FullCycles, u: &[f64], p: f64) -> Simulated {
    let par = sys.params_at(p);
    let model = FullModel::new(par).unwrap();
    let y0 = inertial(&u[..6], par.omega, 0.0);
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-12,
            atol: 1e-13,
            ..Options::default()
        },
        ..ExactOptions::default()
    };
    let sol = integrate(&model, 0.0, &y0, u[6], &opts, &OutputTimes::None, &[]).unwrap();
    let want = inertial(&u[..6], par.omega, u[6]);
    let free = |m: &jeffcott::stick_slip::ModeInterval| m.mode == Mode::Free;
    let t_free: f64 = sol
        .modes
        .iter()
        .filter(|m| free(m))
        .map(|m| m.t_end - m.t_start)
        .sum();
    Simulated {
        closure: (0..6)
            .map(|i| (sol.y_final[i] - want[i]).abs())
            .fold(0.0, f64::max),
        contact_fraction: 1.0 - t_free / u[6],
        crossings: sol
            .modes
            .windows(2)
            .filter(|w| free(&w[0]) != free(&w[1]))
            .count(),
    }
}

/// One period of the branch's cycle `q` by the simulator: it closes (to 1e-8) and has the
/// cycle's crossings of `rho = 1` and its contact fraction, to 1e-6: a crossing's time moves
/// by the error of `rho` (about 1e-11 at these tolerances) over the crossing's rate, which is
/// down to 1.1e-4 at the branch's end (a brief contact between two lift-offs), so 1e-7 per
/// crossing, four crossings, over a period of 1.96.
fn simulator_agrees(sys: &FullCycles, u: &[f64], p: f64, info: &CycleInfo) {
    let s = simulate_period(sys, u, p);
    // (1e-12 to 1.5e-10 on 2026-12-25: the orbit's rtol 1e-11 over a period.)
    assert!(
        s.closure < 1e-8,
        "p = {p}: simulator off by {:e}",
        s.closure
    );
    assert!(
        (s.contact_fraction - info.contact_fraction).abs() < 1e-6,
        "p = {p}: contact fraction {} vs {}",
        s.contact_fraction,
        info.contact_fraction
    );
    assert_eq!(s.crossings, info.switches, "p = {p}");
}

/// The Fig. 7 example's branch of the full model at `kappa = 1e4`, from its Hopf point
/// through `PD`, grazing (`GR`) and a fold right past it (`LPC`), and back to a second
/// fold: near the Hopf point the cycle's multipliers are `exp(lambda T)` of the whirl's
/// eigenvalues and its period `2 pi / w`; past grazing the cycle leaves the stator twice
/// (then four times) per period, and the simulator's period from the branch's start returns
/// to it.
#[test]
fn the_full_models_branch_passes_grazing_into_partial_rub() {
    let sys = full(1e4);
    let b = full_branch_from_hopf(&sys, 2.0653, &settings(3.0)).unwrap();
    let (pd, gr, lpc) = (first(&b, "PD"), first(&b, "GR"), first(&b, "LPC"));
    let (pd, gr, lpc) = (pd.unwrap(), gr.unwrap(), lpc.unwrap());
    assert!(pd < gr && gr < lpc, "PD {pd}, GR {gr}, LPC {lpc}");

    // The first cycle against the whirl at its Hopf point.
    let eq = equilibrium_branch(
        params(1e4),
        EqModel::Full,
        EqParam::Omega,
        2.06,
        2.07,
        &Settings::default(),
    )
    .unwrap();
    let hb = eq.specials.iter().find(|s| s.label == "HB").unwrap();
    let e = &eq.points[hb.index].eig;
    // The critical pair: the eigenvalue with positive imaginary part nearest the axis.
    let k = (0..e.re.len())
        .filter(|&i| e.im[i] > 0.0)
        .min_by(|&i, &j| e.re[i].abs().total_cmp(&e.re[j].abs()))
        .unwrap();
    let w = e.im[k];
    let q0 = &b.points[0];
    assert!((q0.p - hb.omega).abs() < 1e-3, "{} vs {}", q0.p, hb.omega);
    let t_hopf = std::f64::consts::TAU / w;
    assert!(
        (q0.info.period - t_hopf).abs() < 1e-5,
        "{} {t_hopf}",
        q0.info.period
    );
    // The unstable contact-mode pair: |mu| = exp(Re lambda T).
    let re_max = e.re.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let want = (re_max * q0.info.period).exp();
    let got = q0.info.floquet.max_modulus();
    docs_say(&format!("`max_re` {re_max:.3} at the Hopf point"));
    // (4e-6 apart at the first cycle's amplitude 0.02, 2026-12-25.)
    assert!((got - want).abs() < 1e-4 * want, "{got} vs {want}");
    assert_eq!(q0.info.switches, 0);

    // Past grazing: partial contact, and the simulator agrees over one period.
    // (Not `GR` itself, 4e-14 deep: there the time in free flight moves like the rounding
    // of `rho` over the crossing rate, about 3e-7; grazing_brackets_the_lift_off checks it.)
    let after: Vec<_> = b
        .points
        .iter()
        .filter(|q| q.info.switches > 0 && q.label != "GR")
        .collect();
    assert!(after.len() > 5, "{} points past GR", after.len());
    for q in after.iter().step_by(after.len() / 3) {
        assert!(q.info.f_n_min < 0.0, "{}", q.info.f_n_min);
        assert!(q.info.contact_fraction < 1.0, "{:?}", q.info);
        simulator_agrees(&sys, &q.u, q.p, &q.info);
    }
    // And before it, in full contact.
    let before = b.points.iter().find(|q| (q.p - 2.5).abs() < 0.05).unwrap();
    assert_eq!(before.info.switches, 0);
    assert_eq!(before.info.contact_fraction, 1.0);
    simulator_agrees(&sys, &before.u, before.p, &before.info);
    grazing_brackets_the_lift_off(&sys, &b);
    second_fold_has_two_cycles(&sys, &b);
    the_branch_crosses_where_a_brief_contact_vanishes(&sys, &b);
    every_change_of_crossings_is_a_located_grazing(&sys, &b);
}

/// The radius extremum of the cycle `u` at `p` nearest `rho = 1` (or, with `t_ref`, nearest
/// in time to it), inside the period: `(t_e, rho_e - 1)`.
fn extremum(sys: &FullCycles, u: &[f64], p: f64, t_ref: Option<f64>) -> (f64, f64) {
    let end = sys.orbit(p, &u[..6], u[6], false).unwrap();
    let inside = end
        .interior_radius_extrema(u[6])
        .map(|(t, z)| (*t, radius(z) - 1.0));
    match t_ref {
        Some(r) => inside.min_by(|a, b| (a.0 - r).abs().total_cmp(&(b.0 - r).abs())),
        None => inside.min_by(|a, b| a.1.abs().total_cmp(&b.1.abs())),
    }
    .unwrap()
}

/// The grazing `q` (a `GR` of the branch) located again without the engine: the cycles
/// solved by Newton at fixed `Omega` 1e-6 and 2e-6 from it towards its neighbour `nb` on
/// the side where the grazing extremum stays on one side of `rho = 1` (no brief excursion,
/// a smooth map), each from the branch's chord between them, and the secant root of that
/// extremum's height. Both cycles cross `rho = 1` `switches` times per period; the root is
/// `q`'s parameter to what the orbit resolves of `rho` (its rtol 1e-11, twice: the two
/// heights) over the height's rate in Omega (7e-11 of 1.9e-9 and 7e-13 of 4.9e-11 on
/// 2026-12-25); the secant's own error, the height's curvature times 1e-12 over that
/// rate, is not allowed for: it must be below that.
fn secant_agrees(sys: &FullCycles, q: &CyclePoint, nb: &CyclePoint, switches: usize) {
    let (t_e, h_g) = extremum(sys, &q.u, q.p, None);
    assert!(h_g.abs() < 1e-11, "GR at {}: height {h_g:e}", q.p);
    let at = |d: f64| {
        let s = d / (nb.p - q.p);
        let guess: Vec<f64> =
            q.u.iter()
                .zip(&nb.u)
                .map(|(a, b)| a + s * (b - a))
                .collect();
        let (u, info) = cycle_at(sys, &guess, q.p + d);
        assert_eq!(
            info.switches,
            switches,
            "{}: the smooth side's count",
            q.p + d
        );
        (q.p + d, extremum(sys, &u, q.p + d, Some(t_e)).1)
    };
    let d = 1e-6 * (nb.p - q.p).signum();
    let ((p1, h1), (p2, h2)) = (at(d), at(2.0 * d));
    let rate = ((h2 - h1) / (p2 - p1)).abs();
    let root = p1 - h1 * (p2 - p1) / (h2 - h1);
    assert!(
        (root - q.p).abs() < 2e-11 / rate,
        "GR {} vs secant {root}, the height's rate {rate:e}",
        q.p
    );
}

/// The README example's branch ended, before 2026-12-25, in a failed step at Ω = 2.91494:
/// a brief contact between the two lift-offs of each period (4 crossings), its peak 9e-8
/// above `rho = 1`, where the shooting map's derivative changes like `kappa sqrt(h)`. The
/// branch now locates that grazing (`GR`, its peak at `rho = 1`), and crosses into cycles
/// without the brief contact (2 crossings), a new piece. The grazing's parameter is the
/// secant root of the peak's height on the smooth side ([`secant_agrees`]); the simulator
/// closes a cycle of the new piece.
fn the_branch_crosses_where_a_brief_contact_vanishes(sys: &FullCycles, b: &CycleBranch) {
    let k = (1..b.points.len() - 1)
        .find(|&k| b.points[k].label == "GR" && b.kinks.contains(&k))
        .expect("a crossed grazing");
    let (before, g, after) = (&b.points[k - 1], &b.points[k], &b.points[k + 1]);
    assert_eq!((before.info.switches, after.info.switches), (4, 2));
    // The last cycle with the contact is past the grazing in Omega: the fold in the layer.
    let fl = |q: &CyclePoint| (q.info.floquet.max_modulus(), q.info.floquet.n_unstable());
    docs_say(&format!(
        "its last cycle with the contact is at {:.8} (largest multiplier {:.2}, {} unstable), {:.1e} past the grazing, whose cycle has {:.2} and {} unstable",
        before.p,
        fl(before).0,
        fl(before).1,
        before.p - g.p,
        fl(g).0,
        fl(g).1
    ));
    assert!(
        before.p > g.p && after.p < g.p,
        "{} {} {}",
        before.p,
        g.p,
        after.p
    );
    secant_agrees(sys, g, after, 2);
    let q = &b.points[k + 5];
    assert_eq!(q.info.switches, 2);
    simulator_agrees(sys, &q.u, q.p, &q.info);
    docs_say(&format!("a grazing at Ω = {:.8}", g.p));
}

/// Wherever two neighbouring points of the branch cross `rho = 1` a different number of
/// times per period, a located `GR` lies between them: its orbit has an extremum at `rho =
/// 1` (to 1e-11), and, for the first such grazing past the crossing above, bisection on
/// the number of crossings of the cycles solved at fixed Omega brackets it.
fn every_change_of_crossings_is_a_located_grazing(sys: &FullCycles, b: &CycleBranch) {
    every_change_has_its_grazing(sys, b);
    let n = b.points.len();
    let crossed = (1..n - 1)
        .find(|&k| b.points[k].label == "GR" && b.kinks.contains(&k))
        .unwrap();
    let k = (crossed + 2..n - 1)
        .find(|&k| b.points[k].label == "GR")
        .expect("a grazing past the crossing");
    let (q0, g, q1) = (&b.points[k - 1], &b.points[k], &b.points[k + 1]);
    let (_, h) = extremum(sys, &g.u, g.p, None);
    assert!(h.abs() < 1e-11, "{h:e}");
    let (mut lo, mut hi) = ((q0.p, q0.info.switches), (q1.p, q1.info.switches));
    assert_ne!(lo.1, hi.1);
    for _ in 0..24 {
        let mid = 0.5 * (lo.0 + hi.0);
        let (_, info) = cycle_at(sys, &g.u, mid);
        if info.switches == lo.1 {
            lo.0 = mid;
        } else {
            assert_eq!(info.switches, hi.1, "at {mid}");
            hi.0 = mid;
        }
    }
    // The count changes where the extremum's height is below what the orbit resolves of
    // `rho` (its rtol 1e-11: 2.2e-12 here), so the two agree to the bracket's width plus
    // that over the height's rate in Omega (1.3e-3 here: 7.7e-9).
    let h_at = |d: f64| {
        let (u, _) = cycle_at(sys, &g.u, g.p + d);
        extremum(sys, &u, g.p + d, None).1
    };
    let rate = (h_at(1e-8) - h_at(-1e-8)).abs() / 2e-8;
    let width = (hi.0 - lo.0).abs();
    assert!(
        (g.p - 0.5 * (lo.0 + hi.0)).abs() < width + 1e-11 / rate,
        "GR {} vs bracket {lo:?} {hi:?}, height's rate {rate:e}",
        g.p
    );
    docs_say(&format!("the next at Ω = {:.8}", g.p));
}

/// Every change in the number of crossings of `rho = 1` between two neighbouring points of
/// `b` (not across a kink) has a `GR` at one of the two, and every `GR` has a radius
/// extremum at `rho = 1` to 1e-10 (the orbit resolves `rho` to about 1e-11; a grazing
/// located by bisection is within 6e-11 of its points' distance).
fn every_change_has_its_grazing(sys: &FullCycles, b: &CycleBranch) {
    let n = b.points.len();
    for k in 1..n {
        let (q0, q1) = (&b.points[k - 1], &b.points[k]);
        if q0.info.switches != q1.info.switches && !b.kinks.contains(&k) {
            assert!(
                q0.label == "GR" || q1.label == "GR",
                "{} ({}) to {} ({}): no GR",
                q0.p,
                q0.info.switches,
                q1.p,
                q1.info.switches
            );
        }
    }
    for g in b.points.iter().filter(|q| q.label == "GR") {
        let (_, h) = extremum(sys, &g.u, g.p, None);
        assert!(h.abs() < 1e-10, "GR at {}: height {h:e}", g.p);
    }
}

/// At `kappa = 2e4` the README example's branch passes many changes of its crossings per
/// period (up to 14 crossings), each a located grazing (two of them, on 2026-12-25, by
/// bisection, where the bordered Newton swung between the sides).
#[test]
fn the_stiffer_stators_branch_locates_each_of_its_grazings() {
    let sys = full(2e4);
    let b = full_branch_from_hopf(&sys, 2.0653, &settings(3.0)).unwrap();
    let most = b.points.iter().map(|q| q.info.switches).max().unwrap();
    assert!(most >= 10, "{most}");
    every_change_has_its_grazing(&sys, &b);
}

/// The cycle solved by Newton at fixed `p` from `u` (the physical orbits, no location).
fn cycle_at(sys: &FullCycles, u: &[f64], p: f64) -> (Vec<f64>, CycleInfo) {
    let (v, _) = newton_fixed_p(&Shooting(sys.clone()), u, p, 1e-11, 20).unwrap();
    let info = sys.info(&v, p).unwrap();
    (v, info)
}

/// `GR`, located on the contact-only orbits, is the physical grazing: its smallest normal
/// force is zero to the location's tolerance, and the physical cycle solved at fixed
/// `Omega` 1e-4 on either side is in full contact before it and leaves the stator after.
fn grazing_brackets_the_lift_off(sys: &FullCycles, b: &CycleBranch) {
    let piece = &b.pieces[0];
    let s = piece.specials.iter().find(|s| s.label == "GR").unwrap();
    assert!(s.located, "GR unlocated: bracket {:e}", s.bracket);
    let q = b.points.iter().find(|q| q.label == "GR").unwrap();
    // (-4.4e-10 on 2026-12-25, in force units; the equilibrium's F_n is about 5.)
    assert!(
        q.info.f_n_min.abs() < 1e-6,
        "F_n min at GR {:e}",
        q.info.f_n_min
    );
    docs_say(&format!("grazing (`GR`) at Ω = {:.5}", q.p));
    let (_, lo) = cycle_at(sys, &q.u, q.p - 1e-4);
    let (_, hi) = cycle_at(sys, &q.u, q.p + 1e-4);
    assert!(lo.switches == 0 && lo.f_n_min > 0.0, "{lo:?}");
    assert!(hi.switches == 2 && hi.f_n_min < 0.0, "{hi:?}");
}

/// The second fold (`LPC`), just past where a second minimum of the radius reaches the
/// stator: at `Omega` 2e-5 past it the branch's points on either side converge, by Newton
/// at that fixed `Omega`, to two distinct cycles (two and four crossings of `rho = 1` per
/// period), each closed by the inertial simulator; at the fold a non-trivial multiplier is
/// 1.
fn second_fold_has_two_cycles(sys: &FullCycles, b: &CycleBranch) {
    let folds: Vec<usize> = (0..b.points.len())
        .filter(|&i| b.points[i].label == "LPC")
        .collect();
    assert!(folds.len() >= 2, "{} LPCs", folds.len());
    let (k, f) = (folds[1], &b.points[folds[1]]);
    docs_say(&format!("a second fold (`LPC`) at Ω = {:.5}", f.p));
    let near_one = f
        .info
        .floquet
        .nontrivial()
        .iter()
        .map(|m| (m.0 - 1.0).hypot(m.1))
        .fold(f64::INFINITY, f64::min);
    // (6.4e-6 on 2026-12-25.)
    assert!(near_one < 1e-4, "no multiplier at 1: {near_one:e}");
    let p = f.p + 2e-5;
    // The nearest point at or past `p` on each side of the fold.
    let before = (0..k).rev().find(|&i| b.points[i].p >= p).unwrap();
    let after = (k + 1..b.points.len())
        .find(|&i| b.points[i].p >= p)
        .unwrap();
    let (ua, ia) = cycle_at(sys, &b.points[before].u, p);
    let (ub, ib) = cycle_at(sys, &b.points[after].u, p);
    let gap = (0..7).map(|i| (ua[i] - ub[i]).abs()).fold(0.0, f64::max);
    assert!(gap > 1e-6, "one cycle, not two: {gap:e}");
    // The second minimum touches the stator just before the fold: two crossings per
    // period on the side the branch comes from, four on the other.
    assert_eq!((ia.switches, ib.switches), (2, 4), "{ia:?} {ib:?}");
    for (u, info) in [(&ua, &ia), (&ub, &ib)] {
        simulator_agrees(sys, u, p, info);
    }
}

/// The monodromy through a lift-off and a touch-down (saltation = identity, the field being
/// continuous at `rho = 1`) against central differences of the flow map.
#[test]
fn the_monodromy_through_lift_off_matches_finite_differences() {
    let sys = full(1e4);
    let h = nearest_full_hopf(&sys, 2.3, 0.5).unwrap();
    let field = FullField::new(params(1e4)).unwrap();
    // The whirl with an outward radial kick: the rotor leaves the stator and comes back.
    let mut z0 = h.z_eq;
    let rho = radius(&z0);
    z0[3] += 0.3 * z0[0] / rho;
    z0[4] += 0.3 * z0[1] / rho;
    let t = 1.5;
    let mut opts = OrbitOptions::default();
    opts.ode.rtol = 1e-12;
    opts.ode.atol = 1e-13;
    let end = integrate_full_orbit(&field, &z0, t, true, &opts).unwrap();
    assert!(end.crossings.len() >= 2, "{:?}", end.crossings);
    let n = end.crossings.len();
    docs_say(&format!("monodromy through {n} lift-offs and touch-downs"));
    let phi = end.phi.unwrap();
    for j in 0..6 {
        let hj = 1e-6;
        let (mut zp, mut zm) = (z0, z0);
        zp[j] += hj;
        zm[j] -= hj;
        let fp = integrate_full_orbit(&field, &zp, t, false, &opts).unwrap();
        let fm = integrate_full_orbit(&field, &zm, t, false, &opts).unwrap();
        for i in 0..6 {
            let fd = (fp.z[i] - fm.z[i]) / (2.0 * hj);
            // Central differences: truncation ~ h^2 |phi'''|, rounding ~ rtol |z| / h.
            let tol = 1e-5 * (1.0 + fd.abs());
            assert!(
                (phi[i * 6 + j] - fd).abs() < tol,
                "({i}, {j}): {} vs {fd}",
                phi[i * 6 + j]
            );
        }
    }
}

/// As `kappa` grows the full model's period doubling tends to the rigid model's like
/// `1 / kappa`: the distance falls by 4 for `kappa` 1e4 -> 4e4.
#[test]
fn the_full_models_period_doubling_tends_to_the_rigid_models_like_1_over_kappa() {
    let rigid = RigidCycles {
        base: params(1e4),
        param: CycleParam::Omega,
        opts: OrbitOptions::default(),
    };
    let h = nearest_hopf(&rigid, 2.0653, 0.5, 0.01, 1e-12).unwrap();
    let start = start_at_hopf(&rigid, &h, 0.05).unwrap();
    let rb = continue_cycles(&rigid, &start, &settings(2.3)).unwrap();
    let pd_rigid = first(&rb, "PD").unwrap();
    let pd = |kappa: f64| {
        let b = full_branch_from_hopf(&full(kappa), 2.0653, &settings(2.3)).unwrap();
        first(&b, "PD").unwrap()
    };
    let (d1, d4) = (pd(1e4) - pd_rigid, pd(4e4) - pd_rigid);
    let ratio = d1 / d4;
    assert!(d1 > 0.0 && d4 > 0.0, "{d1} {d4}");
    // (4.012 on 2026-12-25: d1 = 2.08e-3, d4 = 5.17e-4.)
    assert!((ratio - 4.0).abs() < 0.1, "ratio {ratio} ({d1:e}, {d4:e})");
}

/// The switch at the full model's period doubling: the doubled orbit starts at twice the
/// period, is not closed over one period of the single orbit (it is the flip vector's
/// amplitude away after `T`), and its largest multiplier is the square of the single
/// orbit's (the contact mode over two periods).
#[test]
fn the_doubled_orbit_at_the_full_models_period_doubling() {
    let sys = full(1e4);
    let b = full_branch_from_hopf(&sys, 2.0653, &settings(2.3)).unwrap();
    let q = b.points.iter().find(|q| q.label == "PD").unwrap();
    let start = start_at_full_pd(&sys, &q.u, q.p, 0.02).unwrap();
    let (t1, t2) = (q.info.period, start.u[6]);
    assert!((t2 - 2.0 * t1).abs() < 1e-3, "{t2} vs 2 x {t1}");
    let half = integrate_full_orbit(
        &sys.field(start.p).unwrap(),
        &start.u[..6].try_into().unwrap(),
        0.5 * t2,
        false,
        &OrbitOptions::default(),
    )
    .unwrap();
    let gap = (0..6)
        .map(|i| (half.z[i] - start.u[i]).abs())
        .fold(0.0, f64::max);
    assert!(
        gap > 1e-3,
        "the doubled orbit closes after one period: {gap:e}"
    );
    let info = sys.info(&start.u, start.p).unwrap();
    let (m1, m2) = (q.info.floquet.max_modulus(), info.floquet.max_modulus());
    assert!((m2 - m1 * m1).abs() < 1e-2 * m2, "{m2} vs {m1}^2");
}

/// The branch at `Omega = 2.5` in `mu_o` from the Hopf point near 0.1, for both models.
fn branch_to_the_second_hopf_point(full_model: bool) -> CycleBranch {
    let mut base = params(1e4);
    base.omega = 2.5;
    let set = Settings {
        p_min: 0.0,
        p_max: 0.4,
        direction: 1.0,
        ..ContinuationOptions::default().cycle_settings().unwrap()
    };
    if full_model {
        let sys = FullCycles::new(base, CycleParam::MuO);
        full_branch_from_hopf(&sys, 0.1, &set).unwrap()
    } else {
        let sys = RigidCycles {
            base,
            param: CycleParam::MuO,
            opts: OrbitOptions::default(),
        };
        let h = nearest_hopf(&sys, 0.1, 0.5, 0.01, 1e-12).unwrap();
        let start = start_at_hopf(&sys, &h, 0.05).unwrap();
        // Without the end at the Hopf point the engine turns there (an `LPC`) and
        // retraces the branch: the same PD points again.
        let raw = continue_cycles(&sys, &start, &set).unwrap();
        let pds: Vec<f64> = raw
            .points
            .iter()
            .filter(|q| q.label == "PD")
            .map(|q| q.p)
            .collect();
        assert!(pds.len() >= 4, "{pds:?}");
        assert!(pds
            .iter()
            .any(|a| pds.iter().filter(|b| (*a - **b).abs() < 1e-8).count() == 2));
        continue_cycles_to_hopf(&sys, &start, &set).unwrap()
    }
}

/// A branch that meets another Hopf point of the whirl ends there (`HB`): where the cycles'
/// continuation (shooting) ends, the equilibria's continuation has its Hopf point, and the
/// cycle has collapsed onto the equilibrium (its twist amplitude a few thousandths of the
/// branch's largest).
#[test]
fn a_branch_ends_at_the_second_hopf_point_where_its_cycle_collapses() {
    for (full_model, model) in [(false, EqModel::Rigid), (true, EqModel::Full)] {
        let b = branch_to_the_second_hopf_point(full_model);
        let last = b.points.last().unwrap();
        assert_eq!(last.label, "HB", "{:?}", b.end);
        assert!(matches!(&b.end, EndReason::Terminal { label } if label == "HB"));
        let mut base = params(1e4);
        base.omega = 2.5;
        base.friction.sign = jeffcott::SignModel::Exact;
        let eq = equilibrium_branch(base, model, EqParam::MuO, 0.25, 0.35, &Settings::default());
        let eq = eq.unwrap();
        let hb = eq.specials.iter().find(|s| s.label == "HB").unwrap();
        // (Rigid 0.30381441 both ways; full: the branch point past the unlocated turn at
        // 0.30370839, the whirl's Hopf point at 0.30370910.)
        assert!((last.p - hb.mu_o).abs() < 2e-6, "{} vs {}", last.p, hb.mu_o);
        let widest = b
            .points
            .iter()
            .map(|q| q.info.amplitude_theta)
            .fold(0.0, f64::max);
        assert!(last.info.amplitude_theta < 5e-3 * widest, "{:?}", last.info);
    }
}

/// The branch of the stator contact mode's Hopf point of the README example's parameters
/// (`jeffcott continue cycles --model full --mu-o 0.1 --from-hopf 1.0078 --range 1.0:TO`).
fn contact_mode_branch(to: f64) -> (FullCycles, CycleBranch) {
    contact_mode_branch_at(1e4, to)
}

/// [`contact_mode_branch`] at stator stiffness `kappa`.
fn contact_mode_branch_at(kappa: f64, to: f64) -> (FullCycles, CycleBranch) {
    let sys = full(kappa);
    let set = Settings {
        p_min: 1.0,
        p_max: to,
        direction: 1.0,
        ..ContinuationOptions::default().cycle_settings().unwrap()
    };
    let b = full_branch_from_hopf(&sys, 1.0078, &set).unwrap();
    (sys, b)
}

/// The stator contact mode's cycles (frequency about `sqrt(kappa)`, `l1` of order 1e-6)
/// grow at the Hopf point of the equilibria's own continuation (to 1e-7) with its period
/// `2 pi / w` until they graze (`GR`, located, `F_n` min zero); past grazing the rotor
/// leaves the stator twice per period and the parameter moves (up to 1.3, no fold).
#[test]
fn the_stator_contact_modes_cycles_grow_at_its_hopf_point_until_they_graze() {
    let (sys, b) = contact_mode_branch(1.3);
    let mut base = params(1e4);
    base.friction.sign = jeffcott::SignModel::Exact;
    let eq = equilibrium_branch(
        base,
        EqModel::Full,
        EqParam::Omega,
        1.0,
        1.1,
        &Settings::default(),
    );
    let eq = eq.unwrap();
    let hb = eq
        .specials
        .iter()
        .find(|s| s.label == "HB" && s.located)
        .unwrap();
    let h = nearest_full_hopf(&sys, 1.0078, 0.1).unwrap();
    assert!((h.p - hb.omega).abs() < 1e-9 && (h.frequency - 100.0).abs() < 1.0);
    let gr = b.points.iter().position(|q| q.label == "GR").unwrap();
    assert!(
        b.points[gr].located && gr >= 3 && gr < b.fixed_amplitude,
        "{gr}"
    );
    let t_h = std::f64::consts::TAU / h.frequency;
    for (k, q) in b.points[..gr].iter().enumerate() {
        assert!(
            (q.p - hb.omega).abs() < 1e-7,
            "{k}: {} vs {}",
            q.p,
            hb.omega
        );
        assert!(
            (q.info.period - t_h).abs() < 1e-6 * t_h,
            "{k}: {}",
            q.info.period
        );
        assert_eq!(q.info.switches, 0, "{k}");
        assert!(q.info.f_n_min > 0.0 && (k == 0 || q.info.f_n_min < b.points[k - 1].info.f_n_min));
    }
    assert!(
        b.points[gr].info.f_n_min.abs() < 1e-8,
        "{:?}",
        b.points[gr].info
    );
    assert!((b.points[gr].p - hb.omega).abs() < 1e-7);
    for w in b.points[gr + 1..].windows(2) {
        assert!(
            w[1].p > w[0].p && w[1].info.f_n_min < 0.0,
            "{} {}",
            w[0].p,
            w[1].p
        );
        assert_eq!(w[1].info.switches, 2, "{}", w[1].p);
    }
    assert!(
        matches!(b.end, EndReason::ParameterBound { .. }),
        "{:?}",
        b.end
    );
    docs_say(&format!("`GR` at Ω = {:.7}", b.points[gr].p));
    docs_say(&format!(
        "here `w = {:.2}` at `Omega = {:.8}`",
        h.frequency, hb.omega
    ));
    docs_say(&format!(
        "{:.1e} from the equilibria's Hopf point",
        b.points[gr].p - hb.omega
    ));
    let m = 1.0 - b.points[gr].info.floquet.max_modulus();
    assert!(m > 0.0 && m < 1e-8, "{m:e}");
    docs_say(&format!("largest non-trivial one is `1 - {m:.1e}`"));
    let below = |f: f64| {
        b.points
            .iter()
            .find(|q| q.info.contact_fraction < f)
            .unwrap()
            .p
    };
    docs_say(&format!(
        "falls to 0.5 by Ω = {:.5} and to 0.1 by {:.4}",
        below(0.5),
        below(0.1)
    ));
}

/// At `mu_o = 0.05` the full model's first Hopf point along `Omega` is the contact mode's
/// too: its branch starts through grazing as well, passes an `NS` and reaches the bound.
#[test]
fn the_contact_modes_branch_at_mu_o_0_05() {
    let sys = FullCycles::new(params(1e4).with_mu_o(0.05), CycleParam::Omega);
    let set = Settings {
        p_min: 0.9,
        p_max: 3.0,
        direction: 1.0,
        ..ContinuationOptions::default().cycle_settings().unwrap()
    };
    let b = full_branch_from_hopf(&sys, 2.0068, &set).unwrap();
    assert!(b.fixed_amplitude > 0);
    assert!(
        matches!(b.end, EndReason::ParameterBound { .. }),
        "{:?}",
        b.end
    );
    let (gr, ns) = (first(&b, "GR").unwrap(), first(&b, "NS").unwrap());
    docs_say(&format!(
        "the branch has `GR` at {gr:.8} and `NS` at {ns:.8}"
    ));
}

/// At `Omega = 1.2` the contact mode's partial-rub cycle is stable (largest multiplier
/// below 0.999, deflated), the simulator closes it, and the simulator's orbit of the
/// perturbed forward whirl (unstable by the contact mode, 1e-6 off in `u'`) settles on it:
/// over `tau` 1800..2400 its radius spans the cycle's range to 1e-4, it lifts off once per
/// cycle period, and its time in contact is the cycle's fraction.
#[test]
fn the_perturbed_whirl_settles_on_the_contact_modes_partial_rub_cycle() {
    let (sys, b) = contact_mode_branch(1.3);
    let omega = 1.2;
    let k = b.points.iter().position(|q| q.p > omega).unwrap();
    let (u, _) =
        newton_fixed_p(&Shooting(sys.clone()), &b.points[k - 1].u, omega, 1e-10, 30).unwrap();
    let info = sys.info(&u, omega).unwrap();
    let end = sys.orbit(omega, &u[..6], u[6], true).unwrap();
    assert!(
        info.floquet.max_modulus() < 0.999 && info.floquet.n_unstable() == 0,
        "{info:?}"
    );
    assert!(info.floquet.trivial_error() < 1e-6, "{info:?}");
    assert_eq!(info.switches, 2);
    simulator_agrees(&sys, &u, omega, &info);

    let par = sys.params_at(omega);
    let mut whirl = par;
    whirl.friction.sign = jeffcott::SignModel::Exact;
    let eq = equilibrium_branch(
        whirl,
        EqModel::Full,
        EqParam::Omega,
        omega,
        omega + 1e-3,
        &Settings::default(),
    );
    let mut z = eq.unwrap().points[0].z.clone();
    z[3] += 1e-6;
    let y0 = inertial(&z, omega, 0.0);
    let (t_a, t_b) = (1800.0, 2400.0);
    let n = 60_000;
    let times: Vec<f64> = (0..=n)
        .map(|i| t_a + (t_b - t_a) * i as f64 / n as f64)
        .collect();
    let opts = ExactOptions {
        ode: Options {
            rtol: 1e-10,
            atol: 1e-12,
            ..Options::default()
        },
        ..ExactOptions::default()
    };
    let model = FullModel::new(par).unwrap();
    let sol = integrate(
        &model,
        0.0,
        &y0,
        t_b,
        &opts,
        &OutputTimes::Times(times),
        &[],
    )
    .unwrap();
    let rho = sol.y.iter().map(|y| y[0].hypot(y[1]));
    let (lo, hi) = (
        rho.clone().fold(f64::INFINITY, f64::min),
        rho.fold(0.0, f64::max),
    );
    assert!(
        (lo - end.rho.0).abs() < 1e-4 && (hi - end.rho.1).abs() < 1e-4,
        "simulated rho {lo}..{hi}, cycle {:?}",
        end.rho
    );
    let free = |m: &jeffcott::stick_slip::ModeInterval| m.mode == Mode::Free;
    let window: Vec<_> = sol.modes.iter().filter(|m| m.t_end > t_a).collect();
    let lift_offs = window
        .windows(2)
        .filter(|w| !free(w[0]) && free(w[1]))
        .count() as f64;
    let periods = (t_b - t_a) / info.period;
    assert!(
        (lift_offs - periods).abs() <= 1.0,
        "{lift_offs} lift-offs in {periods} periods"
    );
    let t_free: f64 = window
        .iter()
        .filter(|m| free(m))
        .map(|m| m.t_end.min(t_b) - m.t_start.max(t_a))
        .sum();
    let fraction = 1.0 - t_free / (t_b - t_a);
    // One period's contact (0.026 of 1.23) at either end of the window: 5e-5 of it.
    assert!(
        (fraction - info.contact_fraction).abs() < 2e-4,
        "{fraction} vs {}",
        info.contact_fraction
    );
}

/// Where the partial-rub cycle's free flight nears the rotating frame's origin, both
/// extrema of its whirl angle (the phase condition) lie near the origin, where the
/// condition degenerates (a false fold, then the same cycles retraced). The branch is
/// restarted there at the cycle's largest radius with the radius-extremum condition (a
/// kink of the branch): the same cycle (Newton at that parameter from the restarted start
/// keeps its period to 1e-9 and its smallest `F_n`), no `LPC`, each `NS` once, and the
/// branch goes on (past `Omega = 3`).
#[test]
fn the_contact_modes_branch_is_restarted_at_its_largest_radius_near_the_origin() {
    let (sys, b) = contact_mode_branch(4.8);
    assert!(b.points.iter().all(|q| q.label != "LPC"));
    let ns: Vec<f64> = b
        .points
        .iter()
        .filter(|q| q.label == "NS")
        .map(|q| q.p)
        .collect();
    assert_eq!(ns.len(), 1, "{ns:?}");
    let k = *b.kinks.first().expect("a restart");
    let (before, after) = (&b.points[k - 1], &b.points[k]);
    let near = jeffcott::continuation::periodic::full::START_NEAR_ORIGIN;
    assert!(
        radius(&before.u) < 1.1 * near && radius(&after.u) > 0.5,
        "{k}"
    );
    let (next, u) = rephase(&sys, &before.u, before.p).unwrap();
    assert_eq!(next.phase, FullPhase::RadiusExtremum);
    let (u, _) = newton_fixed_p(&Shooting(next.clone()), &u, before.p, 1e-10, 30).unwrap();
    let info = next.info(&u, before.p).unwrap();
    assert!((info.period - before.info.period).abs() < 1e-9 * before.info.period);
    assert!((info.f_n_min - before.info.f_n_min).abs() < 1e-6 * before.info.f_n_min.abs());
    assert!(
        (after.p - before.p).abs() < 1e-5,
        "{} {}",
        before.p,
        after.p
    );
    assert!(b.points.iter().any(|q| q.p > 3.0), "{:?}", b.end);
    docs_say(&format!("`NS` at Ω = {:.7}", ns[0]));
    docs_say(&format!("restarted at Ω = {:.5}", before.p));
    // The pieces past the restart have its phase condition.
    the_branch_steps_over_a_grazing_and_goes_on(&next, &b);
}

/// Near Ω = 3.11094 a step of the contact mode's branch went over the grazing of a
/// maximum of the radius (2 crossings of `rho = 1` per period, then 4): the cycles with the
/// new brief contact leave the grazing backwards in Omega (the branch folds inside the
/// `kappa sqrt(h)` layer), so the step landed past that fold and the engine followed the
/// new cycles back towards the grazing, until its step failed there. The branch now drops
/// that retraced stretch, puts the located grazing (`GR`) in its place, and goes on from
/// the first cycle past it, away from the grazing: the grazing's parameter is the secant
/// root of the maximum's height on the side without the contact; the new piece moves away
/// (Omega decreasing) and is closed by the simulator.
fn the_branch_steps_over_a_grazing_and_goes_on(sys: &FullCycles, b: &CycleBranch) {
    let k = (1..b.points.len() - 1)
        .find(|&k| b.points[k].label == "GR" && b.kinks.contains(&(k + 1)))
        .expect("a stepped-over grazing");
    let (before, g, after) = (&b.points[k - 1], &b.points[k], &b.points[k + 1]);
    assert_eq!((before.info.switches, after.info.switches), (2, 4));
    assert!(
        before.p < g.p && after.p < g.p,
        "{} {} {}",
        before.p,
        g.p,
        after.p
    );
    secant_agrees(sys, g, before, 2);
    for w in b.points[k + 1..k + 20].windows(2) {
        assert!(w[1].p < w[0].p, "{} then {}", w[0].p, w[1].p);
        assert_eq!(w[1].info.switches, 4);
    }
    let q = &b.points[k + 10];
    simulator_agrees(sys, &q.u, q.p, &q.info);
    docs_say(&format!("grazing at Ω = {:.8}", g.p));
    docs_say(&format!("landed at Ω = {:.7}, past the fold", after.p));
    docs_say(&format!(
        "the largest multiplier jumping from {:.2} to {:.0}",
        before.info.floquet.max_modulus(),
        after.info.floquet.max_modulus()
    ));
    let pd = b.points[k..]
        .iter()
        .find(|q| q.label == "PD")
        .expect("a PD");
    docs_say(&format!("`PD` at {:.5}", pd.p));
    docs_say(&format!("400 points at {:.5}", b.points.last().unwrap().p));
    assert_eq!(b.points.len(), 400);
}

/// The contact mode's rub-impact cycles at `Omega = 1.3` (the branch's end at the range's
/// bound) for `kappa` = 1e4, 2e4, 4e4: each impact lasts half a period of the stator spring,
/// `pi / sqrt(kappa)` (the rotor's unit mass on the spring `kappa`), to 0.5 % (damping,
/// friction and the orbit's curvature make it slightly shorter), and the period converges
/// like `1 / kappa` (successive differences fall by a factor 2 to 2.6).
#[test]
fn the_contact_modes_impacts_last_half_a_stator_period_and_converge_as_kappa_grows() {
    let mut periods = Vec::new();
    for kappa in [1e4, 2e4, 4e4] {
        let (_, b) = contact_mode_branch_at(kappa, 1.3);
        assert!(
            matches!(b.end, EndReason::ParameterBound { .. }),
            "{kappa}: {:?}",
            b.end
        );
        let last = b.points.last().unwrap();
        assert!((last.p - 1.3).abs() < 1e-8, "{kappa}: {}", last.p);
        assert_eq!(last.info.switches, 2, "{kappa}");
        let contact = last.info.contact_fraction * last.info.period;
        let half = std::f64::consts::PI / kappa.sqrt();
        assert!(
            contact < half && contact > 0.995 * half,
            "{kappa}: {contact} vs {half}"
        );
        periods.push(last.info.period);
    }
    let (d1, d2) = (periods[1] - periods[0], periods[2] - periods[1]);
    assert!(
        d1 > 0.0 && d2 > 0.0 && d1 / d2 > 2.0 && d1 / d2 < 2.6,
        "{periods:?}"
    );
    docs_say(&format!(
        "({:.7}, {:.7}, {:.7}: the differences fall by {:.2})",
        periods[0],
        periods[1],
        periods[2],
        d1 / d2
    ));
}
