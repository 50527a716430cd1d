//! The paper's claims, figure by figure, beside what jeffcott computes: the content of
//! `docs/REPRODUCTION.md`.
//!
//! Every number here is independent of the resolution of the figures' grids: boundary curves
//! solved to 1e-10, eigenvalues, and classifications on fixed small lattices or at fixed
//! points, so the report is the same whether the figures were drawn at full or quick
//! resolution, and a test can check the committed copy is current.

use crate::continuation::backward::curves::{
    backward_curves, boundary_settings, lift_off_start, BackwardCurves, BoundaryCurve, CurveBox,
};
use crate::continuation::slice::{continue_slice, Slice, SliceSpecial};
use crate::dynamics::backward::{backward_cycle, BackwardRegion, BackwardSettings};
use crate::dynamics::bifurcation::{
    bifurcation, eigenvalue_hopf_omega, transitions, BifurcationSpec, Transition, TransitionPoint,
};
use crate::dynamics::{SteadyKind, SteadySettings};
use crate::forward_whirl::{
    compliant_stability, compliant_whirl, existence_argument, forward_whirl_states, rigid_stability,
};
use crate::maps::backward_whirl::{omega_stick, BarthaMass};
use crate::maps::boundaries::{fold_points, lift_off_lines, lift_off_on_stable_root};
use crate::maps::synchronous::{sync_cell, SyncRegion};
use crate::maps::torsion::{torsion_cell, TorsionOptions, TorsionRegion};
use crate::maps::{MapBase, MuM};
use crate::motion::Motion;
use crate::params::PAPER_DELTA_F;
use crate::simulate::{simulate, ModelKind, SimulationSpec};
use crate::{FrictionLaw, Params, SignModel};
use serde::Serialize;

/// Whether jeffcott's computation supports the paper's claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// The computation supports the claim.
    Agrees,
    /// The computation contradicts the claim (the reason says why).
    Differs,
}

/// One claim of the paper and what jeffcott finds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// Figure number.
    pub figure: u32,
    /// The paper's claim, as a short fact.
    pub paper: String,
    /// What jeffcott computes, with numbers.
    pub computed: String,
    /// Agrees or differs.
    pub verdict: Verdict,
    /// For a difference: the reason found.
    pub reason: Option<String>,
    /// A fact the computation itself rests on (closed forms, definitions): it must agree,
    /// and the tests require it to.
    pub must_agree: bool,
}

fn claim(figure: u32, paper: &str, computed: String, agrees: bool, reason: Option<&str>) -> Claim {
    Claim {
        figure,
        paper: paper.to_string(),
        computed,
        verdict: if agrees {
            Verdict::Agrees
        } else {
            Verdict::Differs
        },
        reason: if agrees {
            None
        } else {
            reason.map(str::to_string)
        },
        must_agree: false,
    }
}

/// A claim that must agree (see [`Claim::must_agree`]).
fn fact(figure: u32, paper: &str, computed: String, agrees: bool, reason: Option<&str>) -> Claim {
    Claim {
        must_agree: true,
        ..claim(figure, paper, computed, agrees, reason)
    }
}

/// Fig. 2: the friction laws.
pub fn fig2() -> Vec<Claim> {
    let law = FrictionLaw::Cubic {
        mu_o: 0.1,
        mu_m: 0.05,
        v_m: 0.1,
    };
    // Golden-section search for the minimum of the cubic law on (0, 1) m/s.
    let (mut a, mut b) = (1e-9, 1.0);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..200 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if law.mu_slip(c) < law.mu_slip(d) {
            b = d
        } else {
            a = c
        }
    }
    let v = 0.5 * (a + b);
    let m = law.mu_slip(v);
    vec![fact(
        2,
        "Cubic law (mu_o = 0.1, v_m = 0.1, mu_m = 0.05) falls to its minimum mu_m at |v| = v_m, then rises; Coulomb stays at mu_o",
        format!("minimum {m:.6} at v = {v:.6} m/s; mu(0+) = {:.6}", law.mu_slip(1e-12)),
        (m - 0.05).abs() < 1e-9 && (v - 0.1).abs() < 1e-6,
        Some("the minimum is elsewhere"),
    )]
}

/// The parameters of the claims computed with the paper's regularised law (Eq. 20,
/// `delta_f = 1e8`): Figs. 3, 4 (eigenvalues), 6, 8. Stated here, not taken from
/// [`Params::default`] (exact friction), so a change of the default cannot move them.
fn regularised_params() -> Params {
    Params::default().with_sign(SignModel::Regularised {
        delta_f: PAPER_DELTA_F,
    })
}

/// The parameters of Fig. 7's claims: exact set-valued friction, as `jeffcott figures`
/// draws the figure (`bifurcation` defaults to it), stated rather than defaulted.
fn exact_params() -> Params {
    Params::default().with_sign(SignModel::Exact)
}

fn base(law: FrictionLaw, zeta_t: f64) -> MapBase {
    let mut p = regularised_params();
    p.friction.law = law;
    p.zeta_t = zeta_t;
    MapBase::new(p)
}

/// Fig. 3: forward synchronous whirl without torsion.
pub fn fig3() -> Vec<Claim> {
    let mut out = Vec::new();
    let coulomb = base(FrictionLaw::Coulomb { mu_o: 0.5 }, 0.01);
    let p = coulomb.params;
    let lines = lift_off_lines(p.zeta_b, p.m_b);
    let on_stable: Vec<f64> = lines
        .iter()
        .map(|l| l.omega)
        .filter(|&w| {
            [0.05, 0.5, 1.0]
                .iter()
                .all(|&mu| lift_off_on_stable_root(&coulomb, w, mu) == Some(true))
        })
        .collect();
    out.push(fact(
        3,
        "The lift-off boundary (F_n = 0) is a vertical dashed line in (Omega, mu), left of which contact is lost",
        format!(
            "F_n = 0 does not depend on mu: Omega = {} (roots of the lift-off condition); on the stable root for mu_o = 0.05, 0.5, 1: Omega = {}",
            lines.iter().map(|l| format!("{:.6}", l.omega)).collect::<Vec<_>>().join(", "),
            on_stable.iter().map(|w| format!("{w:.6}")).collect::<Vec<_>>().join(", ")
        ),
        on_stable.len() == 1,
        Some("the stable root crosses F_n = 0 on more than one line"),
    ));
    let cell = sync_cell(&coulomb, 2.0, 0.6);
    out.push(fact(
        3,
        "At mu = 0.6, Omega = 2 (Fig. 4's point) forward whirl with contact exists",
        format!(
            "region {} (Eq. 24's argument {:.4})",
            cell.region.name(),
            existence_argument(&coulomb.at(2.0, 0.6))
        ),
        cell.region == SyncRegion::ForwardWhirl,
        Some("no stable root with contact there"),
    ));
    // Cubic law: fold against mu_o and against mu_m, compared with Coulomb's, at Omega = 1.
    let cubic = base(
        FrictionLaw::Cubic {
            mu_o: 0.5,
            mu_m: 0.5 / 1.5,
            v_m: 0.25,
        },
        0.01,
    );
    let mut cubic = cubic;
    cubic.family = crate::maps::LawFamily::Cubic {
        v_m: 0.25,
        mu_m: MuM::Ratio(1.5),
    };
    let fold = |b: &MapBase, w: f64| {
        fold_points(b, w)
            .into_iter()
            .filter(|f| f.sign > 0.0)
            .map(|f| f.mu_o)
            .next()
    };
    let w = 2.0;
    let (fc, fq) = (fold(&coulomb, w), fold(&cubic, w));
    let (below, below_as_mu_m) = match (fc, fq) {
        (Some(c), Some(q)) => (q < c, q / 1.5 < c),
        _ => (false, false),
    };
    out.push(claim(
        3,
        "With cubic friction (v_m = 0.25, mu_m = mu_o/1.5) the existence boundary drops below the Coulomb line at lower Omega",
        format!(
            "at Omega = {w} (slip speed 0.22 m/s < v_m): Coulomb fold mu_o = {}; cubic fold mu_o = {}, i.e. mu_m = {}",
            fc.map(|v| format!("{v:.4}")).unwrap_or("-".into()),
            fq.map(|v| format!("{v:.4}")).unwrap_or("-".into()),
            fq.map(|v| format!("{:.4}", v / 1.5)).unwrap_or("-".into()),
        ),
        below,
        if below_as_mu_m {
            Some("drawn against mu_o the cubic boundary lies above the Coulomb one (the cubic mu is below mu_o at these speeds); the paper's description fits only with mu_m = mu_o/1.5 as the ordinate")
        } else {
            Some("the cubic fold is neither below Coulomb against mu_o nor against mu_m")
        },
    ));
    out
}

/// Fig. 4: coexisting motions at mu = 0.6, Omega = 2.
pub fn fig4() -> Vec<Claim> {
    let mut p = regularised_params().with_mu_o(0.6);
    p.omega = 2.0;
    // The simulations use the exact set-valued friction; the eigenvalues below the
    // regularised law (they hardly depend on it: forward whirl slips at v_rel = 22).
    let mut pe = p;
    pe.friction.sign = crate::SignModel::Exact;
    let mut free = SimulationSpec::new(
        ModelKind::Full,
        pe,
        vec![-0.6553, -0.0873, 0.0, 0.1746, -1.3106, 0.0],
    );
    free.t_end = 100.0;
    free.transient = 50.0;
    let mut backward =
        SimulationSpec::new(ModelKind::Full, pe, vec![1.001, 0.0, 0.0, 0.0, -20.0, 0.0]);
    backward.t_end = 20.0;
    backward.transient = 10.0;
    let name = |s: &SimulationSpec| simulate(s).map(|r| r.motion).ok();
    let (mf, mb) = (name(&free), name(&backward));
    let w = forward_whirl_states(&p, true)[0];
    let rigid = rigid_stability(&p, &w)
        .map(|e| e.max_re())
        .unwrap_or(f64::NAN);
    let comp = compliant_whirl(&p, &w).and_then(|c| compliant_stability(&p, &c).ok());
    let mut growth = Vec::new();
    for kappa in [1e4, 1e6] {
        let mut q = p;
        q.kappa = kappa;
        let g = compliant_whirl(&q, &w)
            .and_then(|c| compliant_stability(&q, &c).ok())
            .map(|e| e.max_re())
            .unwrap_or(f64::NAN);
        growth.push(g);
    }
    let comp_re = comp.as_ref().map(|e| e.max_re()).unwrap_or(f64::NAN);
    vec![
        claim(
            4,
            "Free whirl without contact is reached from some initial conditions",
            format!("from (-0.6553, -0.0873, 0, 0.1746, -1.3106, 0): {}", mf.map(|m| m.name()).unwrap_or("failed")),
            mf == Some(Motion::FreeWhirl),
            Some("the motion did not settle in free whirl"),
        ),
        claim(
            4,
            "Self-excited backward whirl is reached from other initial conditions",
            format!("from (1.001, 0, 0, 0, -20, 0): {}", mb.map(|m| m.name()).unwrap_or("failed")),
            mb == Some(Motion::BackwardWhirl),
            Some("the motion did not settle in backward whirl"),
        ),
        claim(
            4,
            "Forward whirl with contact coexists with them (it is stable: Fig. 3)",
            format!(
                "rigid stator: stable (largest Re {rigid:+.4}); full model, kappa = 1e4: unstable, contact-mode pair Re {comp_re:+.4} at Im {:.1}; Re {:+.4} at kappa = 1e6",
                comp.as_ref().map(|e| e.leading_im()).unwrap_or(f64::NAN),
                growth[1]
            ),
            comp_re < 0.0,
            Some("the paper's stability assumes a rigid stator; on the compliant stator the contact mode (frequency ~ sqrt(kappa)) is a friction-induced flutter growing at about mu_o Omega - zeta_b for every kappa, so the whirl is not an attractor of the full model; simulation from 1e-6 away grows at the eigenvalue's rate and ends in backward whirl"),
        ),
        basin_claim(),
    ]
}

/// Shares of the attractors of `jeffcott basins` over an `x` by `y'` lattice at Fig. 4's
/// point (full model, exact Coulomb friction, `mu_o = 0.6`, `Omega = 2`), the other
/// components of the start 0 (`y = theta = x' = theta' = 0`), in [`Attractor::ALL`] order
/// and failures last.
///
/// [`Attractor::ALL`]: crate::dynamics::basins::Attractor::ALL
pub fn fig4_basin_shares(x: (f64, f64, usize), dy: (f64, f64, usize)) -> Vec<(&'static str, f64)> {
    use crate::dynamics::basins::{settle, Attractor, BasinPlane, BasinProblem, BasinSettings};
    use crate::maps::GridAxis;
    use rayon::prelude::*;
    let p = BasinProblem {
        model: ModelKind::Full,
        params: exact_params().with_mu_o(0.6),
        settings: BasinSettings::default(),
    };
    let (Ok(a), Ok(b)) = (
        GridAxis::new(x.0, x.1, x.2),
        GridAxis::new(dy.0, dy.1, dy.2),
    ) else {
        return Vec::new();
    };
    let base = ModelKind::Full.default_state();
    let Ok(plane) = BasinPlane::new(ModelKind::Full, base, ["x", "dy"], a, b) else {
        return Vec::new();
    };
    let got: Vec<Option<Attractor>> = (0..plane.len())
        .into_par_iter()
        .map(|k| settle(&p, &plane.state(k)).ok().map(|c| c.attractor))
        .collect();
    let n = got.len() as f64;
    let share =
        |f: &dyn Fn(&Option<Attractor>) -> bool| got.iter().filter(|g| f(g)).count() as f64 / n;
    let mut v: Vec<(&'static str, f64)> = Attractor::ALL
        .iter()
        .map(|a| (a.name(), share(&|g| *g == Some(*a))))
        .collect();
    v.push(("failed", share(&|g| g.is_none())));
    v
}

fn basin_claim() -> Claim {
    let wide = fig4_basin_shares((-1.5, 1.5, 11), (-25.0, 25.0, 11));
    let near = fig4_basin_shares((-1.2, 0.0, 7), (-4.0, 1.0, 6));
    let get = |v: &[(&str, f64)], k: &str| v.iter().find(|(n, _)| *n == k).map_or(0.0, |e| e.1);
    let text = |v: &[(&str, f64)]| {
        let parts: Vec<String> = v
            .iter()
            .filter(|(_, f)| *f > 0.0)
            .map(|(n, f)| format!("{n} {:.1} %", 100.0 * f))
            .collect();
        if parts.is_empty() {
            "failed".to_string()
        } else {
            parts.join(", ")
        }
    };
    let three = ["free-whirl", "forward-whirl", "backward-whirl"]
        .iter()
        .all(|k| get(&wide, k) + get(&near, k) > 0.0);
    claim(
        4,
        "The three motions (free whirl, forward whirl with contact, backward whirl) coexist at mu = 0.6, Omega = 2, each reached from its own initial conditions",
        format!(
            "basins (`jeffcott basins`, initial x, y' with y = theta = x' = theta' = 0): 11 x 11 lattice of [-1.5, 1.5] x [-25, 25]: {}; 7 x 6 lattice of [-1.2, 0] x [-4, 1] around the free orbit's state: {}",
            text(&wide),
            text(&near)
        ),
        three,
        Some("only two motions coexist: backward whirl is reached from almost every initial state, free whirl only from a small patch around its own orbit's state at drive phase 0 (x = -0.6553, y' = -1.3106), forward whirl from none (it is unstable on the compliant stator, the row above); docs/basins.md"),
    )
}

/// Fig. 5: Bartha's bound, Eq. (28).
pub fn fig5() -> Vec<Claim> {
    let p = Params::default();
    let m = omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, 0.1);
    let t = omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Total, 0.1);
    vec![fact(
        5,
        "Pure-stick backward whirl needs Omega above Eq. (28), a bound that falls as mu_o grows",
        format!(
            "at mu_o = 0.1: Omega > {m:.4} with the rotor mass M (the paper's omega_n, zeta), {t:.4} with M + m (the model's own limit); at mu_o = 1: {:.4}",
            omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, 1.0)
        ),
        m > omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, 1.0),
        Some("the bound does not fall with mu_o"),
    )]
}

fn lattice_counts(b: &MapBase, lc: bool) -> (usize, usize, usize) {
    let opt = TorsionOptions {
        limit_cycles: lc,
        compliant: false,
        ..TorsionOptions::default()
    };
    let (mut hopf, mut yellow, mut green) = (0, 0, 0);
    for i in 0..8 {
        for j in 0..8 {
            let w = 0.9 + 3.0 * i as f64 / 7.0;
            let mu = 0.05 + 0.9 * j as f64 / 7.0;
            match torsion_cell(b, w, mu, &opt).map(|c| c.region) {
                Ok(TorsionRegion::HopfLiftOff) => {
                    hopf += 1;
                    yellow += 1
                }
                Ok(TorsionRegion::HopfCycle) => {
                    hopf += 1;
                    green += 1
                }
                Ok(TorsionRegion::Hopf) => hopf += 1,
                _ => {}
            }
        }
    }
    (hopf, yellow, green)
}

/// Figs. 6 and 8: forward whirl with torsion, on a fixed 8 x 8 lattice (Omega 0.9..3.9,
/// mu_o 0.05..0.95).
pub fn fig6_8() -> Vec<Claim> {
    let (h0, y0, g0) = lattice_counts(&base(FrictionLaw::Coulomb { mu_o: 0.5 }, 0.0), true);
    let (h1, y1, g1) = lattice_counts(&base(FrictionLaw::Coulomb { mu_o: 0.5 }, 0.01), true);
    let cubic = |zt: f64| {
        let mut b = base(
            FrictionLaw::Cubic {
                mu_o: 0.5,
                mu_m: 0.5 / 1.5,
                v_m: 1.0,
            },
            zt,
        );
        b.family = crate::maps::LawFamily::Cubic {
            v_m: 1.0,
            mu_m: MuM::Ratio(1.5),
        };
        lattice_counts(&b, false).0
    };
    let (c01, c1) = (cubic(0.01), cubic(0.1));
    vec![
        claim(
            6,
            "Coulomb friction alone gives Hopf instability of forward whirl with torsion (no velocity weakening needed)",
            format!("Hopf-unstable lattice points: {h0} of 64 (zeta_t = 0), {h1} of 64 (zeta_t = 0.01)"),
            h0 > 0 && h1 > 0,
            Some("no Hopf instability with Coulomb friction"),
        ),
        claim(
            6,
            "Increasing the torsional damping reduces the region where the rotor breaks contact (yellow)",
            format!("lift-off after Hopf: {y0} points at zeta_t = 0, {y1} at zeta_t = 0.01; limit cycle in contact: {g0} and {g1} (regularised friction, delta_f = 1e8)"),
            y1 < y0,
            Some("the lift-off region does not shrink with zeta_t"),
        ),
        fig6_grazing("a", 0.0, 0.35, (2.0, 3.0)),
        fig6_grazing("b", 0.01, 0.1, (1.5, 3.0)),
        fig6_coexistence(),
        fig6b_doubled_coexistence(),
        fig6a_column_coexistence(),
        claim(
            8,
            "Fig. 8 (cubic, v_m = 1, mu_m = mu_o/1.5) shows Hopf regions; the caption says zeta_t = 0.01, the text zeta_t = 0.1",
            format!("Hopf-unstable lattice points: {c01} of 64 at zeta_t = 0.01, {c1} at zeta_t = 0.1"),
            c01 > 0 && c1 > 0,
            Some("only zeta_t = 0.01 (the caption) has Hopf regions; at zeta_t = 0.1 (the text) every point in contact is stable, so the text's value is a slip"),
        ),
    ]
}

/// The axes of the 100 x 100 torsion maps the coexistence claims pick their cells from
/// (the figures' recipes: Omega 0.5..4, mu_o 0..1).
fn fig6_axes() -> (crate::maps::GridAxis, crate::maps::GridAxis) {
    use crate::maps::GridAxis;
    let (Ok(w), Ok(m)) = (GridAxis::new(0.5, 4.0, 100), GridAxis::new(0.0, 1.0, 100)) else {
        unreachable!("fixed axes")
    };
    (w, m)
}

/// A torsion cell's region name and its transient's end time (`NaN` without one), or
/// `error`.
fn fate<E>(cell: &Result<crate::maps::torsion::TorsionCell, E>) -> (&'static str, f64) {
    match cell {
        Ok(c) => (c.region.name(), c.cycle.map_or(f64::NAN, |r| r.t_end)),
        Err(_) => ("error", f64::NAN),
    }
}

/// Fig. 6(a), beyond the paper: a cell of the 100 x 100 map (Omega 0.5..4, mu_o 0..1, exact
/// friction) where the perturbed equilibrium lifts off (yellow) while the continued
/// Hopf-born cycle is stable and in contact there (`coexisting_cycle = true`), decided as
/// `jeffcott map --lc-method continuation` decides it: the row's plan
/// ([`crate::maps::torsion_continuation::row_plan`], here on the row's nodes 30..=40 only,
/// which hold the Hopf point) and the cell's transient.
fn fig6_coexistence() -> Claim {
    use crate::maps::torsion::torsion_cell_planned;
    use crate::maps::torsion_continuation::row_plan;
    let (w_axis, m_axis) = fig6_axes();
    let (w, m) = (w_axis.value(35), m_axis.value(69));
    let b = MapBase::new(Params {
        zeta_t: 0.0,
        ..exact_params()
    });
    let nodes: Vec<f64> = (30..=40).map(|k| w_axis.value(k)).collect();
    let plan = row_plan(&b, m, &nodes);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let cell = torsion_cell_planned(&b, w, m, &opt, Some(&plan));
    let stretch = plan.stable_cycles.iter().find(|s| s.contains(w));
    let (region, t_end) = fate(&cell);
    let coexists = cell
        .as_ref()
        .is_ok_and(|c| c.coexisting_cycle == Some(true));
    claim(
        6,
        "(beyond the paper) yellow is the fate of the perturbed equilibrium only: a stable motion in contact can coexist with its lift-off",
        format!(
            "zeta_t = 0, (Omega, mu_o) = ({w:.4}, {m:.4}), a cell of the 100 x 100 map: the perturbed equilibrium is {region} (F_n = 0 at tau = {t_end:.0}, exact friction), while the period-1 cycle continued from the Hopf point at Omega = {} is stable and in contact for Omega {}; the map marks such cells (coexisting_cycle = true, outlined in blue)",
            stretch.map_or("-".into(), |s| format!("{:.5}", s.hopf_omega)),
            stretch.map_or("-".into(), |s| format!("{:.5}..{:.5}", s.lo, s.hi)),
        ),
        coexists,
        Some("no coexistence found at this cell"),
    )
}

/// Fig. 6(b), beyond the paper: a cell of the 100 x 100 map (Omega 0.5..4, mu_o 0..1, exact
/// friction, zeta_t = 0.01) past the `PD` of the row's Hopf-born cycle, where the perturbed
/// equilibrium lifts off while the period-2 orbit born at the `PD` is stable and in contact
/// (`coexisting_cycle = true` through a doubled orbit), decided as `jeffcott map
/// --lc-method continuation` decides it: the row's plan
/// ([`crate::maps::torsion_continuation::row_plan`], here on the row's nodes 40..=70 only,
/// which hold the Hopf point, the `PD` and the doubled orbit's first stretch) and the
/// cell's transient. The test `a_stable_doubled_orbit_in_contact_coexists_with_lift_off_in_fig_6b`
/// confirms the orbit at this cell independently (stick-slip integrator, finite-difference
/// multipliers).
fn fig6b_doubled_coexistence() -> Claim {
    use crate::maps::torsion::torsion_cell_planned;
    use crate::maps::torsion_continuation::row_plan;
    let (w_axis, m_axis) = fig6_axes();
    let (w, m) = (w_axis.value(56), m_axis.value(10));
    let b = MapBase::new(Params {
        zeta_t: 0.01,
        ..exact_params()
    });
    let nodes: Vec<f64> = (40..=70).map(|k| w_axis.value(k)).collect();
    let plan = row_plan(&b, m, &nodes);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let cell = torsion_cell_planned(&b, w, m, &opt, Some(&plan));
    let doubled = plan.doubled_at(w);
    let (region, t_end) = fate(&cell);
    let coexists = doubled.is_some()
        && cell
            .as_ref()
            .is_ok_and(|c| c.coexisting_cycle == Some(true));
    claim(
        6,
        "(beyond the paper) past the period doubling of Fig. 6(b)'s Hopf-born cycle, a stable period-2 motion in contact can coexist with the lift-off of the perturbed equilibrium",
        format!(
            "zeta_t = 0.01, (Omega, mu_o) = ({w:.4}, {m:.4}), a cell of the 100 x 100 map: the perturbed equilibrium is {region} (F_n = 0 at tau = {t_end:.0}, exact friction), while the period-{} orbit born at the PD at Omega = {} is stable and in contact for Omega {} (its own multipliers, F_n > 0; the stretch's ends at the grid nodes); coexisting_cycle = true there",
            doubled.map_or(0, |d| d.multiple),
            doubled.map_or("-".into(), |d| format!("{:.5}", d.pd_omega)),
            doubled.map_or("-".into(), |d| format!("{:.5}..{:.5}", d.stretch.lo, d.stretch.hi)),
        ),
        coexists,
        Some("no doubled orbit found at this cell"),
    )
}

/// Fig. 6(a), beyond the paper: a cell of the 100 x 100 map (Omega 0.5..4, mu_o 0..1,
/// exact friction, zeta_t = 0) above the lower Hopf curve, whose row has no Hopf point,
/// where the perturbed equilibrium lifts off while the period-2 orbit born at the `PD` of
/// the column's Hopf-born cycle is stable and in contact (`coexisting_cycle = true` along
/// the column), decided as `jeffcott map --lc-method continuation` decides it: the rows'
/// plans and the column's continuation
/// ([`crate::maps::column_coexistence::column_coexistence`], here on the column's nodes
/// 0..=6 only, which hold the Hopf point and the orbit's stretch) and the cell's
/// transient. The test `a_stable_doubled_orbit_along_the_column_coexists_with_lift_off_in_fig_6a`
/// confirms the orbit at this cell independently (stick-slip integrator,
/// finite-difference multipliers).
fn fig6a_column_coexistence() -> Claim {
    use crate::maps::column_coexistence::column_coexistence;
    use crate::maps::torsion::torsion_cell_planned;
    use crate::maps::torsion_continuation::{row_plan, RowPlan};
    let (w_axis, m_axis) = fig6_axes();
    let (w, j) = (w_axis.value(44), 3);
    let b = MapBase::new(Params {
        zeta_t: 0.0,
        ..exact_params()
    });
    let mu: Vec<f64> = (0..=6).map(|k| m_axis.value(k)).collect();
    let mut plans: Vec<RowPlan> = mu.iter().map(|&m| row_plan(&b, m, &[w])).collect();
    column_coexistence(&b, &[w], &mu, &mut plans);
    let opt = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let m = mu[j];
    let cell = torsion_cell_planned(&b, w, m, &opt, Some(&plans[j]));
    let found = plans[j].column_cycles.iter().find(|c| c.omega == w);
    let (region, t_end) = fate(&cell);
    let coexists = found.is_some_and(|c| c.multiple == 2)
        && cell
            .as_ref()
            .is_ok_and(|c| c.coexisting_cycle == Some(true));
    let marked: Vec<String> = (0..mu.len())
        .filter(|&k| plans[k].column_cycles.iter().any(|c| c.omega == w))
        .map(|k| format!("{:.4}", mu[k]))
        .collect();
    claim(
        6,
        "(beyond the paper) above Fig. 6(a)'s lower Hopf curve, where the rows have no Hopf point of their own, a stable period-2 motion in contact coexists with the lift-off of the perturbed equilibrium",
        format!(
            "zeta_t = 0, (Omega, mu_o) = ({w:.4}, {m:.4}), a cell of the 100 x 100 map: the perturbed equilibrium is {region} (F_n = 0 at tau = {t_end:.0}, exact friction), while the period-{} orbit born at the PD at mu_o = {} of the cycle of the column's Hopf point (mu_o = {}), continued along the column in mu_o, is stable and in contact there (at the column's nodes mu_o = {} of 0..0.0606); coexisting_cycle = true at this cell",
            found.map_or(0, |c| c.multiple),
            found.and_then(|c| c.pd_mu_o).map_or("-".into(), |v| format!("{v:.6}")),
            found.map_or("-".into(), |c| format!("{:.6}", c.hopf_mu_o)),
            if marked.is_empty() { "-".into() } else { marked.join(", ") },
        ),
        coexists,
        Some("no doubled orbit found along the column at this cell"),
    )
}

/// Fig. 6: where the grazing curve of the Hopf-born cycles lies relative to the Hopf
/// boundary, at `zeta_t` through the Hopf point at `mu_o` (in `Omega` inside `hopf_range`),
/// exact friction as Figs. 6/8 are drawn. Checked independently: every curve point's whirl
/// is Hopf-unstable (eigenvalues), and the simulated decision of the map
/// (`maps::torsion`, exact friction) halfway between the curves and 0.15 beyond the grazing
/// curve.
fn fig6_grazing(panel: &str, zeta_t: f64, mu_o: f64, hopf_range: (f64, f64)) -> Claim {
    use crate::continuation::codim2::cycles::{
        cycle_curve_settings, run_cycle_curve, CycleCurveKind,
    };
    use crate::continuation::codim2::ParamBox;
    let p = Params {
        zeta_t,
        ..exact_params()
    }
    .with_mu_o(mu_o);
    let b = MapBase::new(p);
    let paper = format!(
        "Fig. 6({panel}): the Hopf-born cycle stays in contact near the Hopf boundary (green) and lifts off farther from it (yellow)"
    );
    let fail = |why: String| {
        claim(
            6,
            &paper,
            why,
            false,
            Some("the continued grazing curve does not separate the two regions"),
        )
    };
    let Some(h) = eigenvalue_hopf_omega(&b, mu_o, hopf_range.0, hopf_range.1, 1e-10) else {
        return fail(format!("no Hopf point at mu_o = {mu_o}"));
    };
    let bounds = ParamBox {
        omega: (0.5, 4.0),
        mu_o: (0.0, 1.0),
    };
    let c = match run_cycle_curve(
        p,
        CycleCurveKind::Grazing,
        (h, mu_o),
        bounds,
        &cycle_curve_settings(),
    ) {
        Ok(c) => c,
        Err(e) => return fail(format!("grazing curve: {e}")),
    };
    let g = c.start.0;
    let no_lc = TorsionOptions {
        limit_cycles: false,
        compliant: false,
        ..TorsionOptions::default()
    };
    let unstable = c
        .points
        .iter()
        .filter(|q| {
            matches!(
                torsion_cell(&b, q.omega, q.mu_o, &no_lc).map(|c| c.region),
                Ok(TorsionRegion::Hopf)
            )
        })
        .count();
    let lc = TorsionOptions {
        compliant: false,
        ..TorsionOptions::default()
    };
    let side = (g - h).signum();
    // Where the period-1 cycle first loses stability between the Hopf point and grazing
    // (Fig. 7's slice): past it the attractor is another one.
    let loss = fig7_slice(zeta_t, mu_o).and_then(|sl| {
        sl.specials
            .iter()
            .find(|x| {
                x.on == "period-1 cycle"
                    && ["PD", "NS", "LPC"].contains(&x.kind.as_str())
                    && x.stable_before
                    && (x.omega - h) * side > 0.0
                    && (x.omega - h).abs() < (g - h).abs()
            })
            .map(|x| (x.kind.clone(), x.omega))
    });
    let edge = loss.as_ref().map(|l| l.1).unwrap_or(g);
    let (w_in, w_out) = ((edge + h) / 2.0, g + 0.15 * side);
    let region = |w: f64| {
        torsion_cell(&b, w, mu_o, &lc)
            .map(|c| c.region.name().to_string())
            .unwrap_or_else(|e| format!("error ({e:?})"))
    };
    let (r_in, r_out) = (region(w_in), region(w_out));
    let lost = match &loss {
        Some((k, w)) => {
            let wb = (w + g) / 2.0;
            format!(
                "; the cycle is stable only up to its {k} at Omega = {w:.4}, before it grazes: between {w:.4} and the grazing curve the attractor is another (map decision at Omega = {wb:.4}: {})",
                region(wb)
            )
        }
        None => String::new(),
    };
    let (a, z) = (&c.points[0], &c.points[c.points.len() - 1]);
    let agrees =
        r_in == TorsionRegion::HopfCycle.name() && r_out == TorsionRegion::HopfLiftOff.name();
    claim(
        6,
        &paper,
        format!(
            "zeta_t = {zeta_t}: the grazing curve of the cycles born at the Hopf boundary (continued, min F_n = 0) runs from (Omega, mu_o) = ({:.4}, {:.4}) to ({:.4}, {:.4}); {unstable} of its {} points lie where the whirl is Hopf-unstable; at mu_o = {mu_o} it is at Omega = {g:.4}, on the {} side of the Hopf point {h:.4}: between them the cycle stays in contact (map decision at Omega = {w_in:.4}: {r_in}), beyond it the rotor lifts off (Omega = {w_out:.4}: {r_out}){lost}",
            a.omega,
            a.mu_o,
            z.omega,
            z.mu_o,
            c.points.len(),
            if side < 0.0 { "lower-Omega" } else { "higher-Omega" },
        ),
        agrees,
        Some("the continued grazing curve does not separate the two regions"),
    )
}

fn axis(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
        .collect()
}

/// The transitions of the sweep, and where the last run of values without a steady state
/// by the time cap (still in contact) starts.
fn sweep_transitions(
    zeta_t: f64,
    mu_o: f64,
    values: Vec<f64>,
) -> (Vec<TransitionPoint>, Option<f64>) {
    let base = Params {
        zeta_t,
        ..exact_params()
    }
    .with_mu_o(mu_o);
    let spec = BifurcationSpec {
        model: ModelKind::Rigid,
        base,
        param: "omega".into(),
        values,
        initial: None,
        steady: SteadySettings::default(),
        perturbation: 1e-4,
    };
    bifurcation(&spec)
        .map(|b| {
            // The start of the last run of unsettled values (before the end of contact).
            let mut unsettled = None;
            for p in &b {
                match p.steady.kind {
                    SteadyKind::Unconverged => unsettled = unsettled.or(Some(p.value)),
                    SteadyKind::Equilibrium | SteadyKind::Cycle => unsettled = None,
                    _ => {}
                }
            }
            (transitions(&b), unsettled)
        })
        .unwrap_or_default()
}

fn describe(t: &[TransitionPoint]) -> String {
    t.iter()
        .map(|t| {
            format!(
                "{} between Omega = {:.2} and {:.2}",
                t.kind.name(),
                t.from,
                t.to
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Fig. 7: one-parameter diagrams in Omega (rigid model with torsion, Coulomb), swept at a
/// fixed step of 0.02 whatever the figure's resolution, against the eigenvalue crossing.
pub fn fig7() -> Vec<Claim> {
    let mut out = Vec::new();
    let base_a = MapBase::new(
        Params {
            zeta_t: 0.0,
            ..exact_params()
        }
        .with_mu_o(0.35),
    );
    let hopf_a = eigenvalue_hopf_omega(&base_a, 0.35, 2.0, 3.0, 1e-10);
    let (ta, _) = sweep_transitions(0.0, 0.35, axis(2.7, 1.3, 71));
    let kinds: Vec<Transition> = ta.iter().map(|t| t.kind).collect();
    let bracket = |t: &[TransitionPoint], h: Option<f64>| {
        t.iter()
            .find(|t| t.kind == Transition::Hopf)
            .zip(h)
            .is_some_and(|(t, h)| t.from.min(t.to) <= h && h <= t.from.max(t.to))
    };
    out.push(claim(
        7,
        "(a) zeta_t = 0, mu_o = 0.35: a supercritical Hopf bifurcation as Omega decreases, the cycle grows, then lifts off",
        format!(
            "sweeping down (exact friction, as the figure): {}; eigenvalue crossing at Omega = {}",
            describe(&ta),
            hopf_a.map(|h| format!("{h:.6}")).unwrap_or("-".into())
        ),
        kinds.first() == Some(&Transition::Hopf)
            && kinds.contains(&Transition::LiftOff)
            && bracket(&ta, hopf_a),
        Some("the sweep does not show Hopf then lift-off at the eigenvalue crossing"),
    ));
    let base_b = MapBase::new(
        Params {
            zeta_t: 0.01,
            ..exact_params()
        }
        .with_mu_o(0.1),
    );
    let hopf_b = eigenvalue_hopf_omega(&base_b, 0.1, 1.5, 3.0, 1e-10);
    let (tb, unsettled_b) = sweep_transitions(0.01, 0.1, axis(1.9, 3.1, 61));
    let kinds: Vec<Transition> = tb.iter().map(|t| t.kind).collect();
    let order = |k: Transition| kinds.iter().position(|x| *x == k);
    let (h, pd, lo) = (
        order(Transition::Hopf),
        order(Transition::PeriodDoubling),
        order(Transition::LiftOff),
    );
    out.push(claim(
        7,
        "(b) zeta_t = 0.01, mu_o = 0.10: a supercritical Hopf bifurcation, then period doubling as Omega increases, then lift-off",
        format!(
            "sweeping up (exact friction, as the figure): {}{}; eigenvalue crossing at Omega = {}",
            describe(&tb),
            unsettled_b
                .map(|w| format!(" (no steady state by the time cap, in contact, from Omega = {w:.2})"))
                .unwrap_or_default(),
            hopf_b.map(|h| format!("{h:.6}")).unwrap_or("-".into())
        ),
        matches!((h, pd, lo), (Some(a), Some(b), Some(c)) if a < b && b < c) && bracket(&tb, hopf_b),
        Some("the sweep does not show Hopf, period doubling and lift-off in that order"),
    ));
    out.extend(fig7_continuation(&ta, &tb, unsettled_b, hopf_a, hopf_b));
    out
}

/// Fig. 7's slices continued ([`crate::continuation::slice`]), exact friction as drawn.
pub fn fig7_slice(zeta_t: f64, mu_o: f64) -> Option<Slice> {
    let base = Params {
        zeta_t,
        ..exact_params()
    }
    .with_mu_o(mu_o);
    let (from, to) = if zeta_t == 0.0 {
        (2.7, 1.3)
    } else {
        (1.9, 3.1)
    };
    continue_slice(base, from, to).ok()
}

fn special<'a>(s: &'a Slice, kind: &str, on: &str) -> Option<&'a SliceSpecial> {
    s.specials.iter().find(|x| x.kind == kind && x.on == on)
}

fn bracket_of(t: &[TransitionPoint], k: Transition) -> Option<(f64, f64)> {
    t.iter().find(|t| t.kind == k).map(|t| (t.from, t.to))
}

fn inside(b: Option<(f64, f64)>, v: Option<f64>) -> bool {
    b.zip(v)
        .is_some_and(|((a, c), v)| a.min(c) <= v && v <= a.max(c))
}

fn show(v: Option<f64>, d: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.d$}"))
}

fn show_bracket(b: Option<(f64, f64)>) -> String {
    b.map_or("-".into(), |(a, c)| format!("{a:.2}-{c:.2}"))
}

/// The branches of `s` stable at `omega` (between two stable neighbouring points).
fn stable_at(s: &Slice, omega: f64) -> Vec<&'static str> {
    s.curves
        .iter()
        .filter(|c| {
            (1..c.omega.len()).any(|i| {
                let (a, b) = (c.omega[i - 1], c.omega[i]);
                a.min(b) <= omega && omega <= a.max(b) && c.stable[i - 1] && c.stable[i]
            })
        })
        .map(|c| c.name)
        .collect()
}

fn list(v: &[&str]) -> String {
    if v.is_empty() {
        "none".into()
    } else {
        v.join(", ")
    }
}

fn hopf_text(s: &Slice) -> String {
    s.hopf.as_ref().map_or("no HB".into(), |h| {
        format!(
            "HB at Omega = {:.6}, l1 = {} ({})",
            h.omega,
            h.hopf.map_or("-".into(), |c| format!("{:.3e}", c.l1)),
            h.criticality.as_deref().unwrap_or("-")
        )
    })
}

fn hopf_agrees(s: &Slice, eig: Option<f64>, sweep: Option<(f64, f64)>) -> bool {
    let h = s.hopf.as_ref();
    // 1e-6: the branch locates HB to the engine's locate_tol, the crossing is bisected
    // to 1e-10; both are far below it.
    h.zip(eig).is_some_and(|(h, e)| (h.omega - e).abs() < 1e-6)
        && inside(sweep, h.map(|h| h.omega))
        && h.and_then(|h| h.hopf).is_some_and(|c| c.l1 < 0.0)
}

/// Fig. 7's special points by continuation against the sweeps' brackets (issue 12, item 7).
fn fig7_continuation(
    ta: &[TransitionPoint],
    tb: &[TransitionPoint],
    unsettled_b: Option<f64>,
    hopf_a: Option<f64>,
    hopf_b: Option<f64>,
) -> Vec<Claim> {
    let mut out = Vec::new();
    let (Some(sa), Some(sb)) = (fig7_slice(0.0, 0.35), fig7_slice(0.01, 0.1)) else {
        out.push(claim(
            7,
            "continuation of Fig. 7's slices",
            "the continuation failed".into(),
            false,
            Some("the continuation failed"),
        ));
        return out;
    };
    let lo_a = bracket_of(ta, Transition::LiftOff);
    out.push(claim(
        7,
        "(a) continued: the Hopf point of the equilibrium branch is the eigenvalue crossing, in the sweep's Hopf bracket, supercritical",
        format!("{}; eigenvalue crossing {}; sweep Hopf {}", hopf_text(&sa), show(hopf_a, 6), show_bracket(bracket_of(ta, Transition::Hopf))),
        hopf_agrees(&sa, hopf_a, bracket_of(ta, Transition::Hopf)),
        Some("the continued Hopf point is not the sweep's (or not supercritical)"),
    ));
    let gr_a = special(&sa, "GR", "period-1 cycle");
    let after_a = lo_a.map(|b| b.1);
    out.push(claim(
        7,
        "(a) continued: the stable cycle grazes (GR) inside the sweep's lift-off bracket",
        format!(
            "GR at Omega = {} on the period-1 cycle (stable before it: {}); sweep lift-off {}; stable branches in contact at the sweep's first lifted-off value {}: {}",
            show(gr_a.map(|g| g.omega), 5),
            gr_a.is_some_and(|g| g.stable_before),
            show_bracket(lo_a),
            show(after_a, 2),
            list(&after_a.map(|w| stable_at(&sa, w)).unwrap_or_default())
        ),
        inside(lo_a, gr_a.map(|g| g.omega)) && gr_a.is_some_and(|g| g.stable_before),
        Some("the continued GR is not in the sweep's lift-off bracket"),
    ));
    out.push(claim(
        7,
        "(b) continued: the Hopf point of the equilibrium branch is the eigenvalue crossing, in the sweep's Hopf bracket, supercritical",
        format!("{}; eigenvalue crossing {}; sweep Hopf {}", hopf_text(&sb), show(hopf_b, 6), show_bracket(bracket_of(tb, Transition::Hopf))),
        hopf_agrees(&sb, hopf_b, bracket_of(tb, Transition::Hopf)),
        Some("the continued Hopf point is not the sweep's (or not supercritical)"),
    ));
    let pd = special(&sb, "PD", "period-1 cycle");
    let pd_sweep = bracket_of(tb, Transition::PeriodDoubling);
    out.push(claim(
        7,
        "(b) continued: the period-1 cycle doubles (PD) inside the sweep's period-doubling bracket",
        format!(
            "PD at Omega = {}; sweep period doubling {}",
            show(pd.map(|g| g.omega), 5),
            show_bracket(pd_sweep)
        ),
        inside(pd_sweep, pd.map(|g| g.omega)),
        Some("the continued PD is not in the sweep's bracket"),
    ));
    let ns = special(&sb, "NS", "period-2 cycle");
    let gr_b = special(&sb, "GR", "period-1 cycle");
    let lo_b = bracket_of(tb, Transition::LiftOff);
    let band: Vec<&str> = unsettled_b.map(|w| stable_at(&sb, w)).unwrap_or_default();
    let after_b = lo_b.map(|b| b.1);
    out.push(claim(
        7,
        "(b) continued: the sweep's lift-off is the grazing (GR) of a stable continued branch",
        format!(
            "NS of the period-2 cycle at Omega = {} (stable before it: {}); GR of the period-1 cycle at Omega = {} (stable before it: {}); sweep lift-off {}, no steady state from {}; stable branches at {}: {}; in contact at the sweep's first lifted-off value {}: {}",
            show(ns.map(|g| g.omega), 5),
            ns.is_some_and(|g| g.stable_before),
            show(gr_b.map(|g| g.omega), 5),
            gr_b.is_some_and(|g| g.stable_before),
            show_bracket(lo_b),
            show(unsettled_b, 2),
            show(unsettled_b, 2),
            list(&band),
            show(after_b, 2),
            list(&after_b.map(|w| stable_at(&sb, w)).unwrap_or_default())
        ),
        inside(lo_b, gr_b.map(|g| g.omega)) && gr_b.is_some_and(|g| g.stable_before),
        Some("different objects: the doubled orbit loses stability at NS (a torus) below the sweep's band without steady state, and the period-1 cycle grazes on its unstable part beyond the sweep's lift-off, so no continued branch ends where the sweep lifts off; the sweep's lift-off is that of the torus (or chaotic) motion, which continuation of cycles does not follow"),
    ));
    out
}

/// The parameters at `(Omega, mu_o)` with exact set-valued friction, as the figures
/// compute Figs. 9 and 10 (`jeffcott map backward-whirl`, `jeffcott cycle`).
fn backward_params(omega: f64, mu_o: f64) -> Params {
    let mut p = Params::default().with_mu_o(mu_o);
    p.omega = omega;
    p.friction.sign = crate::SignModel::Exact;
    p
}

/// The backward-whirl region at `(Omega, mu_o)` ([`backward_params`]) from the rolling start.
fn backward_region(omega: f64, mu_o: f64) -> BackwardRegion {
    backward_cycle(&backward_params(omega, mu_o), &BackwardSettings::default()).region
}

/// The map's scan at `mu` (`Omega` 0.1 to 1.5, step 0.05, from the rolling start as the
/// map's cells): where contact starts and how many cells are stick-slip.
fn fig9_scan(mu: f64) -> (Option<f64>, usize) {
    let regions: Vec<(f64, BackwardRegion)> = axis(0.1, 1.5, 29)
        .into_iter()
        .map(|w| (w, backward_region(w, mu)))
        .collect();
    let first = regions
        .iter()
        .find(|(_, r)| *r != BackwardRegion::LiftOff)
        .map(|(w, _)| *w);
    let n_ss = regions
        .iter()
        .filter(|(_, r)| *r == BackwardRegion::StickSlip)
        .count();
    (first, n_ss)
}

/// Fig. 9's two boundary curves (`continue backward-whirl-curves` over the quick figures'
/// box, `Omega` 0.1 to 2, `mu_o` 0.01 to 0.3): the stick-onset curve and the lift-off
/// curve (the attracting stick-slip cycle's loss of stability, continued from `mu_o =
/// 0.1`, and below its `GS` point the grazing-sliding boundary: the row at `mu_o = 0.05`), and where the period-1 stick-slip branch at `mu_o = 0.25` loses stability (the
/// lift-off curve does not reach it: docs/backward-whirl.md).
struct Fig9Curves {
    curves: BackwardCurves,
    lift_off_025: Result<f64, String>,
}

fn fig9_curves() -> Fig9Curves {
    let mut p = Params::default().with_mu_o(0.1);
    p.friction.sign = crate::SignModel::Exact;
    let bounds = CurveBox {
        omega: (0.1, 2.0),
        mu_o: (0.01, 0.3),
    };
    let set = boundary_settings();
    let w_hi = (2.0 * omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, 0.25)).max(0.5);
    Fig9Curves {
        curves: backward_curves(&p, bounds, &set),
        lift_off_025: lift_off_start(&p, 0.25, w_hi, 0.1, &set).map(|(_, _, w)| w),
    }
}

/// The periods (points on the section) of the cycles the rolling start settles on at three
/// cells of the figures' Fig. 9 grid (`--omega 0.1:10:200:log`, row `mu_o` = 0.26126 of
/// `0.005:0.3:100`), `Omega` falling towards lift-off (docs/backward-whirl.md, "Fig. 9 on a
/// log grid"; `tests/backward_map.rs` checks them against direct iteration).
fn fig9_doubling() -> Vec<(f64, BackwardRegion, usize)> {
    let mu = 0.26126262626262625;
    [0.2049074689815847, 0.19116440753857022, 0.17834308769319093]
        .into_iter()
        .map(|w| {
            let c = backward_cycle(&backward_params(w, mu), &BackwardSettings::default());
            (w, c.region, c.steady.period)
        })
        .collect()
}

/// Coexistence next to Fig. 9's first doublings, row `mu_o` = 0.26126: the period-1
/// branch's `PD` (continued from `Omega` 0.21 down), the period-2 branch switched onto
/// there and its fold, the periods the rolling start and a start on the doubled branch
/// settle on at the map's cell 0.2049; then the period-2 branch's `PD`, the period-4 branch
/// switched onto there, its fold, the periods two starts (on the period-2 and the period-4
/// branch) settle on at the period-4 branch's stable point nearest 0.18, and where the
/// period-4 branch merges with the period-2 cycle again (docs/backward-whirl.md;
/// `tests/backward_map.rs`, `fig9_period_1_and_period_2_cycles_coexist_next_to_the_doubling`
/// and `fig9_doubled_branch_switched_at_the_pd_is_the_rolling_starts_period_2_branch`).
struct Fig9Coexistence {
    pd: f64,
    fold: f64,
    omega: f64,
    from_rolling: usize,
    from_doubled: usize,
    pd2: f64,
    fold4: f64,
    omega4: f64,
    from_p2: usize,
    from_p4: usize,
    merge: Option<f64>,
}

/// The highest fold of `b` (NaN if none).
fn top_fold(b: &crate::continuation::backward::branch::BackwardBranch) -> f64 {
    b.points
        .iter()
        .filter(|q| q.label == "LPC")
        .map(|q| q.p)
        .fold(f64::NAN, f64::max)
}

fn fig9_coexistence() -> Result<Fig9Coexistence, String> {
    use crate::continuation::arclength::EndReason;
    use crate::continuation::backward::branch::continue_backward;
    use crate::continuation::backward::doubling::continue_backward_at_pd;
    use crate::continuation::periodic::CycleParam;
    let mu = 0.26126262626262625;
    let at = |w: f64| backward_params(w, mu);
    let set = crate::options::ContinuationOptions {
        max_points: Some(400),
        ..Default::default()
    }
    .cycle_settings()?;
    let b1 = continue_backward(&at(0.21), CycleParam::Omega, 0.21, 0.15, &set, 40)?;
    let q1 = b1
        .points
        .iter()
        .find(|q| q.label == "PD")
        .ok_or("no PD on the period-1 branch")?;
    let b2 = continue_backward_at_pd(
        &crate::continuation::backward::cascade::pd_of(&b1, q1),
        (0.21, 0.175),
        &set,
        40,
    )?;
    let fold = top_fold(&b2);
    let stable_nearest =
        |b: &crate::continuation::backward::branch::BackwardBranch, lo: f64, hi: f64, w: f64| {
            b.points
                .iter()
                .filter(|q| q.p > lo && q.p < hi && q.info.floquet.max_modulus() < 1.0)
                .min_by(|a, c| (a.p - w).abs().total_cmp(&(c.p - w).abs()))
                .cloned()
        };
    let omega = 0.2049074689815847;
    let q = stable_nearest(&b2, 0.0, f64::INFINITY, omega)
        .ok_or("no stable point on the period-2 branch")?;
    let mut s = BackwardSettings::default();
    s.steady.shooting = false;
    let settle = |w: f64, z: &[f64]| crate::dynamics::backward::cycle_from(&at(w), z, &s);
    let from_doubled = settle(omega, &q.u[..4]);
    let q2 = b2
        .points
        .iter()
        .find(|q| q.label == "PD")
        .ok_or("no PD on the period-2 branch")?;
    let b4 = continue_backward_at_pd(
        &crate::continuation::backward::cascade::pd_of(&b2, q2),
        (0.21, 0.16),
        &set,
        40,
    )?;
    let fold4 = top_fold(&b4);
    let q4 = stable_nearest(&b4, q2.p, fold4, 0.18)
        .ok_or("no stable point of the period-4 branch above the period-2 branch's PD")?;
    // The period-2 cycle at the period-4 point's Omega, by Newton from the branch's
    // stable point nearest it.
    let near2 = stable_nearest(&b2, 0.0, f64::INFINITY, q4.p).ok_or("no stable period-2 point")?;
    let flow2 = crate::continuation::backward::BackwardFlow::new(
        b2.base,
        b2.param,
        b2.turns,
        near2.stick_start,
    );
    let (_, u2) = crate::continuation::backward::branch::solve_at(&flow2, &near2.u, q4.p)
        .ok_or("no period-2 cycle at the period-4 point")?;
    Ok(Fig9Coexistence {
        pd: q1.p,
        fold,
        omega,
        from_rolling: backward_cycle(&at(omega), &BackwardSettings::default())
            .steady
            .period,
        from_doubled: from_doubled.steady.period,
        pd2: q2.p,
        fold4,
        omega4: q4.p,
        from_p2: settle(q4.p, &u2[..4]).steady.period,
        from_p4: settle(q4.p, &q4.u[..4]).steady.period,
        merge: (b4.end
            == EndReason::Terminal {
                label: "merge".into(),
            })
        .then(|| b4.points.last().map(|q| q.p))
        .flatten(),
    })
}

/// Fig. 9 from its boundary curves, the map's scans (step 0.05) beside them.
pub fn fig9() -> Vec<Claim> {
    let p = Params::default();
    let c = fig9_curves();
    let at = |curve: BoundaryCurve, mu: f64| c.curves.omega_at(curve, mu);
    let lift_off = |mu: f64| {
        if mu == 0.25 {
            c.lift_off_025.clone().ok()
        } else {
            at(BoundaryCurve::LiftOff, mu)
        }
    };
    let mut rows = Vec::new();
    let mut underestimates = true;
    for mu in [0.05, 0.15, 0.25] {
        let bound = omega_stick(p.zeta_b, p.r_over_delta, 0.9, BarthaMass::Rotor, mu);
        let lo = lift_off(mu);
        if lo.is_some_and(|w| w <= bound) {
            underestimates = false;
        }
        let (first, n_ss) = fig9_scan(mu);
        rows.push(format!(
            "mu_o = {mu}: attracting cycle in contact down to Omega = {} ({}), stick onset at {}, Eq. 28: {bound:.3}; map (rolling start) contact from {}, {n_ss} stick-slip points",
            show(lo, 4),
            if mu == 0.25 { "period-1 branch's loss of stability" } else { "lift-off curve" },
            show(at(BoundaryCurve::StickOnset, mu), 4),
            show(first, 2),
        ));
    }
    let lo_run = c
        .curves
        .curves
        .iter()
        .find(|r| r.curve == BoundaryCurve::LiftOff);
    let lo_top = lo_run.and_then(|r| {
        r.points
            .iter()
            .map(|q| q.mu_o)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
    });
    let band = |mu: f64| -> Option<(f64, f64)> {
        Some((lift_off(mu)?, at(BoundaryCurve::StickOnset, mu)?))
    };
    let mut widths = Vec::new();
    let mut band_rows = Vec::new();
    for mu in [0.11, 0.25] {
        let b = band(mu);
        if let Some((a, s)) = b {
            widths.push(s - a);
        }
        let (_, n_ss) = fig9_scan(mu);
        band_rows.push(format!(
            "mu_o = {mu}: stick-slip from Omega = {} to {} (width {}; map: {n_ss} stick-slip points)",
            show(b.map(|b| b.0), 4),
            show(b.map(|b| b.1), 4),
            show(b.map(|b| b.1 - b.0), 4),
        ));
    }
    let failures: Vec<String> = c
        .curves
        .failures
        .iter()
        .map(|(k, e)| format!("{}: {e}", k.name()))
        .chain(
            c.lift_off_025
                .as_ref()
                .err()
                .map(|e| format!("mu_o = 0.25: {e}")),
        )
        .collect();
    let failed = if failures.is_empty() {
        String::new()
    } else {
        format!("; not computed: {}", failures.join("; "))
    };
    vec![
        claim(
            9,
            "Eq. (28) underestimates the true lower boundary (minimum drive speed) of backward whirl",
            format!("{}{failed}", rows.join("; ")),
            underestimates && failures.is_empty(),
            Some("the lift-off curve is the attracting stick-slip cycle's fold above its codim-2 point GS (mu_o about 0.063) and the grazing-sliding boundary below it: at mu_o = 0.05 the cycle's stick interval vanishes there and it ends together with an unstable pure-slip cycle (a non-smooth fold), next to the map's first contact cell"),
        ),
        claim(
            9,
            "The stick-slip region vanishes for mu_o > 0.1: above it lift-off occurs directly from pure stick",
            format!(
                "stick-slip band between the lift-off and stick-onset curves: {}; the lift-off curve reaches mu_o = {}; at mu_o = 0.2613, from the rolling start towards lift-off: {}{}{failed}",
                band_rows.join("; "),
                show(lo_top, 4),
                fig9_doubling()
                    .iter()
                    .map(|(w, r, n)| format!("Omega = {w:.4} {} of period {n}", r.name()))
                    .collect::<Vec<_>>()
                    .join(", "),
                match fig9_coexistence() {
                    Ok(c) => format!(
                        "; the period-1 cycle's PD at Omega = {:.5}, the period-2 branch (switched at it) folds at {:.5} ({}): at Omega = {:.4} the rolling start settles on period {}, a start on the period-2 branch on period {}{}; the period-2 branch's PD at {:.5}, the period-4 branch (switched at it) folds at {:.5} ({}): at Omega = {:.5} starts on the period-2 and period-4 branches settle on periods {} and {}{}; the period-4 branch {}",
                        c.pd,
                        c.fold,
                        if c.fold > c.pd { "above it: a subcritical PD" } else { "not above it" },
                        c.omega,
                        c.from_rolling,
                        c.from_doubled,
                        if c.from_rolling != c.from_doubled { " (coexistence)" } else { "" },
                        c.pd2,
                        c.fold4,
                        if c.fold4 > c.pd2 { "above it: subcritical again" } else { "not above it" },
                        c.omega4,
                        c.from_p2,
                        c.from_p4,
                        if c.from_p2 != c.from_p4 { " (coexistence)" } else { "" },
                        match c.merge {
                            Some(w) => format!("merges with the period-2 cycle at Omega = {w:.5}"),
                            None => "does not merge in 0.16..0.21".to_string(),
                        }
                    ),
                    Err(e) => format!("; coexistence at mu_o = 0.2613 not computed: {e}"),
                }
            ),
            !widths.is_empty() && widths.iter().all(|w| *w <= 0.0),
            Some("a band of stick-slip persists between the lift-off and stick-onset curves above mu_o = 0.1: it narrows but does not vanish, and next to lift-off the rolling start settles on stick-slip cycles of doubled period"),
        ),
    ]
}

/// Fig. 10: the two limit cycles.
pub fn fig10() -> Vec<Claim> {
    let (a, b) = (backward_region(0.66, 0.054), backward_region(7.98, 0.05));
    vec![claim(
        10,
        "Stick-slip limit cycle at Omega ~ 0.66, mu ~ 0.054; pure stick at Omega ~ 7.98, mu ~ 0.05",
        format!("(0.66, 0.054): {}; (7.98, 0.05): {}", a.name(), b.name()),
        a == BackwardRegion::StickSlip && b == BackwardRegion::PureStick,
        Some("the cycles classify otherwise"),
    )]
}

/// Every claim, in figure order.
pub fn claims() -> Vec<Claim> {
    let mut v = fig2();
    v.extend(fig3());
    v.extend(fig4());
    v.extend(fig5());
    let f68 = fig6_8();
    v.extend(f68.iter().filter(|c| c.figure == 6).cloned());
    v.extend(fig7());
    v.extend(f68.into_iter().filter(|c| c.figure == 8));
    v.extend(fig9());
    v.extend(fig10());
    v
}
