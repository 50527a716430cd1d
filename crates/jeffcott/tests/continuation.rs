//! Continuation of equilibria and their codim-2 curves against what could prove them wrong:
//! the eigenvalue crossings that `maps::torsion` bisects, the closed-form fold edge of
//! Eq. (24), the lift-off line derived from Eq. (22), a branch retracing itself backwards,
//! the compliant whirl's own Newton solve, and direct simulation near a Hopf point for the
//! sign of the first Lyapunov coefficient.

use jeffcott::continuation::codim2::{run_curve, Curve, CurveKind, CurveProblem, ParamBox};
use jeffcott::continuation::equilibria::{equilibrium_branch, EqBranch, EqModel, EqParam};
use jeffcott::continuation::Settings;
use jeffcott::dynamics::frame::PsiFrame;
use jeffcott::forward_whirl::{
    compliant_stability, compliant_whirl, existence_argument, forward_whirl_states,
};
use jeffcott::maps::boundaries::fold_points;
use jeffcott::maps::torsion::hopf_in_omega;
use jeffcott::maps::{LawFamily, MapBase, MuM};
use jeffcott::ode::{dop853::Dop853, integrate, Options, OutputTimes};
use jeffcott::stability::eigenvalues;
use jeffcott::{FrictionLaw, Params, SignModel};

/// Fig. 6's parameters: MODEL.md's defaults with `zeta_t = 0.01` and Coulomb friction.
fn fig6(mu_o: f64) -> Params {
    Params {
        zeta_t: 0.01,
        ..Params::default()
    }
    .with_mu_o(mu_o)
}

fn fig6_box() -> ParamBox {
    ParamBox {
        omega: (0.5, 4.8),
        mu_o: (0.0, 1.0),
    }
}

/// The Hopf curve over the Fig. 6(b) box from the issue's start `(2.0653, 0.1)`, of
/// `model` at stator stiffness `kappa`.
fn fig6_hopf_curve(model: EqModel, kappa: f64) -> Curve {
    run_curve(
        Params { kappa, ..fig6(0.1) },
        model,
        CurveKind::Hopf,
        (2.0653, 0.1),
        fig6_box(),
        &Settings::default(),
    )
    .unwrap()
}

/// `(Omega, mu_o)` of a curve's special points labelled `l` (the located ones only if
/// `located`).
fn labelled_points(c: &Curve, l: &str, located: bool) -> Vec<(f64, f64)> {
    c.specials
        .iter()
        .filter(|s| s.label == l && (s.located || !located))
        .map(|s| (s.omega, s.mu_o))
        .collect()
}

/// For each target `(Omega, mu_o)`, its distance to the nearest of `found`.
fn nearest_distances(targets: &[(f64, f64)], found: &[(f64, f64)]) -> Vec<f64> {
    targets
        .iter()
        .map(|t| {
            found
                .iter()
                .map(|f| (f.0 - t.0).hypot(f.1 - t.1))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Eq. (22)'s lift-off line: with `F_n = 0`, Eq. (22a) gives `cos psi = (1 - Omega^2) /
/// (m_b Omega^2)` and Eq. (22b) `sin psi = 2 zeta_b Omega / (m_b Omega^2)` whatever `mu`:
/// with `s = Omega^2`, `(m_b^2 - 1) s^2 + (2 - 4 zeta_b^2) s - 1 = 0`, independent of
/// `mu_o` (and of `kappa`: at `F_n = 0` the stator is not indented). The lower positive root.
fn eq_22_lift_off(p: &Params) -> f64 {
    let (a, b, c) = (p.m_b * p.m_b - 1.0, 2.0 - 4.0 * p.zeta_b * p.zeta_b, -1.0);
    let disc = (b * b - 4.0 * a * c).sqrt();
    [(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)]
        .iter()
        .filter(|s| **s > 0.0)
        .fold(f64::INFINITY, |m, s| m.min(s.sqrt()))
}

fn branch(p: Params, model: EqModel, from: f64, to: f64) -> EqBranch {
    equilibrium_branch(p, model, EqParam::Omega, from, to, &Settings::default()).unwrap()
}

fn hopf_omegas(b: &EqBranch) -> Vec<f64> {
    b.specials
        .iter()
        .filter(|s| s.label == "HB")
        .map(|s| s.omega)
        .collect()
}

#[test]
fn hopf_points_equal_the_crossings_torsion_maps_bisect() {
    let families = [
        LawFamily::Coulomb,
        LawFamily::Cubic {
            v_m: 0.25,
            mu_m: MuM::Ratio(1.5),
        },
    ];
    let mut checked = 0;
    for family in families {
        for mu_o in [0.1, 0.3] {
            let mut p = fig6(mu_o);
            p.friction.law = family.law(mu_o);
            let b = branch(p, EqModel::Rigid, 1.0, 4.8);
            let base = MapBase { params: p, family };
            for w in hopf_omegas(&b) {
                let bisected = hopf_in_omega(&base, mu_o, w - 0.02, w + 0.02, 1e-13).unwrap();
                // Two locations of the same zero of Re(lambda(Omega)): the continuation's to
                // 1e-9 in arclength, the bisection to 1e-13; both from central-difference
                // Jacobians (rounding eps |f| / h ~ 4e-10 in the eigenvalue, slope
                // dRe/dOmega >= 0.05 here), so they agree to 1e-8.
                assert!(
                    (w - bisected).abs() < 1e-8,
                    "mu_o {mu_o}: {w} vs {bisected}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 4, "only {checked} Hopf points");
}

#[test]
fn the_issue_example_has_its_hopf_point_near_2_0653() {
    // The issue's own command starts there: a supercritical Hopf point (the cycle of
    // Fig. 7a is born there) and, at 4.34, a subcritical one.
    let b = branch(fig6(0.1), EqModel::Rigid, 1.0, 4.8);
    let hb: Vec<_> = b.specials.iter().filter(|s| s.label == "HB").collect();
    assert_eq!(hb.len(), 2);
    assert!(b.specials.iter().all(|s| s.located), "{:?}", b.specials);
    assert!((hb[0].omega - 2.0653).abs() < 5e-5);
    assert_eq!(hb[0].criticality.as_deref(), Some("supercritical"));
    assert_eq!(hb[1].criticality.as_deref(), Some("subcritical"));
    // Stability changes exactly at the special points: stable before the first HB.
    for q in &b.points {
        let expect_stable = q.omega < hb[0].omega || q.omega > hb[1].omega;
        if (q.omega - hb[0].omega).abs() > 1e-6 && (q.omega - hb[1].omega).abs() > 1e-6 {
            assert_eq!(q.n_unstable == 0, expect_stable, "at {}", q.omega);
        }
    }
}

#[test]
fn a_branch_continued_backwards_retraces_itself() {
    let fwd = branch(fig6(0.1), EqModel::Rigid, 1.0, 4.8);
    let back = branch(fig6(0.1), EqModel::Rigid, 4.8, 1.0);
    let (hf, mut hb) = (hopf_omegas(&fwd), hopf_omegas(&back));
    hb.reverse();
    assert_eq!(hf.len(), hb.len());
    for (a, b) in hf.iter().zip(&hb) {
        // Each located to 1e-9 in arclength from either side.
        assert!((a - b).abs() < 1e-8, "{a} vs {b}");
    }
    let (s, e) = (&fwd.points[0], back.points.last().unwrap());
    // The end is located to 1e-9 in arclength; the state follows with |dz/ds| <= 1.
    assert!((e.omega - 1.0).abs() < 1e-9);
    for k in 0..4 {
        assert!(
            (s.z[k] - e.z[k]).abs() < 1e-8,
            "{k}: {:?} vs {:?}",
            s.z,
            e.z
        );
    }
}

#[test]
fn branch_points_are_the_closed_form_whirl() {
    // Every point of the rigid branch is a root of Eqs. (29)-(30): psi and theta_o from the
    // closed form at the same Omega, to Newton's tolerance (1e-10 on the residual, well
    // conditioned away from the fold).
    let b = branch(fig6(0.3), EqModel::Rigid, 1.0, 4.8);
    for q in b.points.iter().step_by(7) {
        let p = Params {
            omega: q.omega,
            ..fig6(0.3)
        };
        let near = forward_whirl_states(&p, true)
            .into_iter()
            .map(|w| (w.theta_o - q.theta_o).abs() + (w.gamma_o - q.gamma_o).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(near < 1e-8, "Omega {}: {near}", q.omega);
    }
}

#[test]
fn the_fold_curve_is_eq_24s_closed_form_edge() {
    // Torsion-free (m_t = m_f = 0: theta decouples) and with torsion: torsion does not move
    // psi, so the fold |A| = 1 of Eq. (24) is the same edge (forward_whirl's module doc).
    for (m_t, m_f) in [(0.0, 0.0), (0.01, 0.2)] {
        let p = Params {
            m_t,
            m_f,
            ..fig6(0.9)
        };
        let c = run_curve(
            p,
            EqModel::Rigid,
            CurveKind::Fold,
            (4.0, 0.9),
            fig6_box(),
            &Settings::default(),
        )
        .unwrap();
        assert!(c.points.len() > 20);
        let base = MapBase::new(p);
        for q in &c.points {
            let a = existence_argument(&base.at(q.omega, q.mu_o));
            // Newton holds det F_z to 1e-9; |d det / d mu_o| is O(1) on this edge, and
            // |dA/dmu_o| ~ 1, so |A| = 1 to 1e-8.
            assert!(
                (a.abs() - 1.0).abs() < 1e-8,
                "({}, {}): A = {a}",
                q.omega,
                q.mu_o
            );
            let closed = fold_points(&base, q.omega);
            let d = closed
                .iter()
                .map(|f| (f.mu_o - q.mu_o).abs())
                .fold(f64::INFINITY, f64::min);
            // fold_points polishes A(mu_o) = +-1 to 1e-14: the same 1e-8 bound.
            assert!(
                d < 1e-8,
                "({}, {}): closed form {closed:?}",
                q.omega,
                q.mu_o
            );
        }
    }
}

#[test]
fn the_lift_off_curve_is_the_vertical_line_of_eq_22() {
    let p = fig6(0.1);
    let lower = eq_22_lift_off(&p);
    assert!((lower - 0.833712).abs() < 1e-6, "{lower}");
    let curve = run_curve(
        p,
        EqModel::Rigid,
        CurveKind::LiftOff,
        (1.0, 0.1),
        fig6_box(),
        &Settings::default(),
    )
    .unwrap();
    for q in &curve.points {
        // The condition F_n = 0 is held to Newton's 1e-9 and dF_n/dOmega ~ 5 here.
        assert!((q.omega - lower).abs() < 1e-9, "({}, {})", q.omega, q.mu_o);
    }
    // It spans the box in mu_o: ends located on both edges.
    let ends: Vec<f64> = curve
        .specials
        .iter()
        .filter(|s| s.label == "EP")
        .map(|s| s.mu_o)
        .collect();
    assert_eq!(ends.len(), 2, "{:?}", curve.specials);
    assert!(ends.iter().any(|m| m.abs() < 1e-9) && ends.iter().any(|m| (m - 1.0).abs() < 1e-9));
}

#[test]
fn the_hopf_curve_meets_the_bisected_boundary_and_ends_on_lift_off() {
    let p = fig6(0.1);
    let curve = run_curve(
        p,
        EqModel::Rigid,
        CurveKind::Hopf,
        (2.0653, 0.1),
        fig6_box(),
        &Settings::default(),
    )
    .unwrap();
    let base = MapBase::new(p);
    let mut checked = 0;
    for q in curve.points.iter().step_by(15) {
        if q.label == "LO" || q.f_n < 1e-3 {
            continue;
        }
        if let Some(w) = hopf_in_omega(&base, q.mu_o, q.omega - 0.01, q.omega + 0.01, 1e-13) {
            // As for the Hopf points of a branch: two locations of Re(lambda) = 0, the
            // curve's to Newton's 1e-9 in Re(lambda) over a slope >= 0.01 (1e-7).
            assert!(
                (w - q.omega).abs() < 1e-6,
                "mu_o {}: {} vs {w}",
                q.mu_o,
                q.omega
            );
            checked += 1;
        }
    }
    assert!(checked >= 5, "{checked}");
    // One end on lift-off, at F_n = 0 on the lift-off line; the other on the box edge
    // mu_o = 1 (docs/continuation.md says so).
    let lo = curve
        .specials
        .iter()
        .find(|s| s.label == "LO")
        .expect("ends on lift-off");
    assert!((lo.omega - 0.833712).abs() < 1e-6);
    assert!(curve
        .specials
        .iter()
        .any(|s| s.label == "EP" && (s.mu_o - 1.0).abs() < 1e-9));
    // The criticality changes along it (GH points), and l1 does change sign between the
    // points on either side of each.
    let gh: Vec<usize> = curve
        .specials
        .iter()
        .filter(|s| s.label == "GH")
        .map(|s| s.index)
        .collect();
    assert!(gh.len() >= 2, "{gh:?}");
    for i in gh {
        let (a, b) = (
            curve.points[i - 1].l1.unwrap(),
            curve.points[i + 1].l1.unwrap(),
        );
        assert!(a * b < 0.0, "GH at {i}: l1 {a} then {b}");
        // A zero, not the pole l1 has where an eigenvalue beside the pair is 0 (a ZH point,
        // through which l1 changes sign too): small against its neighbours.
        let at = curve.points[i].l1.unwrap();
        assert!(
            at.abs() < 1e-3 * a.abs().max(b.abs()),
            "GH at {i}: l1 {at} between {a} and {b}"
        );
    }
}

/// The angle between two directions (radians, either orientation), in `[0, pi/2]`.
fn angle(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::PI);
    d.min(std::f64::consts::PI - d)
}

/// The one `ZH` of a curve, as `(Omega, mu_o)`.
fn zero_hopf(c: &jeffcott::continuation::codim2::Curve) -> (f64, f64) {
    let zh: Vec<_> = c.specials.iter().filter(|s| s.label == "ZH").collect();
    assert_eq!(zh.len(), 1, "{:?}", c.specials);
    assert!(zh[0].located);
    (zh[0].omega, zh[0].mu_o)
}

#[test]
fn the_fold_hopf_point_is_where_the_hopf_curve_meets_the_fold_curve() {
    // Figs. 6(a) and 6(b): the Hopf curve touches the fold curve of Eq. (24) at a fold-Hopf
    // (zero-Hopf) point. Two defining systems locate it: on the Hopf curve (Re lambda = 0)
    // the zero of det F_z, on the fold curve (det F_z = 0) the zero of the other
    // eigenvalues' bialternate product; the closed-form fold edge is a third witness.
    // Fig. 8 too (cubic law, v_m = 1), and docs/continuation.md prints the three points.
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation.md"),
    )
    .unwrap();
    let cubic = LawFamily::Cubic {
        v_m: 1.0,
        mu_m: MuM::Ratio(1.5),
    };
    for (zeta_t, family, hopf_from, fold_from) in [
        (0.0, LawFamily::Coulomb, (2.5546, 0.3535), (4.0, 0.9)),
        (0.01, LawFamily::Coulomb, (2.5546, 0.3535), (4.0, 0.9)),
        (0.01, cubic, (2.5, 0.3), (3.0, 0.9)),
    ] {
        let mut p = Params {
            zeta_t,
            ..fig6(0.35)
        };
        p.friction.law = family.law(0.35);
        let run = |kind, from| {
            run_curve(
                p,
                EqModel::Rigid,
                kind,
                from,
                fig6_box(),
                &Settings::default(),
            )
            .unwrap()
        };
        let hopf = run(CurveKind::Hopf, hopf_from);
        let fold = run(CurveKind::Fold, fold_from);
        let (wh, mh) = zero_hopf(&hopf);
        let (wf, mf) = zero_hopf(&fold);
        eprintln!("zeta_t {zeta_t}: ZH hopf ({wh}, {mh}), fold ({wf}, {mf})");
        assert!((wh - wf).abs() < 1e-6 && (mh - mf).abs() < 1e-6);
        let printed = format!("`({wh:.6}, {mh:.6})`");
        assert!(
            docs.contains(&printed),
            "docs/continuation.md should print {printed}"
        );
        let base = MapBase { params: p, family };
        let a = existence_argument(&base.at(wh, mh));
        assert!((a.abs() - 1.0).abs() < 1e-7, "|A| = {}", a.abs());
        // There: a real eigenvalue at 0 beside the Hopf pair (Newton's 1e-9 on either
        // condition over slopes of order 1; the eigenvalues' rounding ~1e-13).
        let i = hopf
            .specials
            .iter()
            .find(|s| s.label == "ZH")
            .unwrap()
            .index;
        let eq = CurveProblem::new(p, EqModel::Rigid, CurveKind::Hopf).at_mu(mh);
        let e = eigenvalues(&eq.jacobian_z(&hopf.points[i].z, wh).unwrap(), 4);
        let real0 = (0..4)
            .filter(|&k| e.im[k].abs() < 1e-12)
            .map(|k| e.re[k].abs())
            .fold(f64::INFINITY, f64::min);
        let pair = (0..4).find(|&k| e.im[k] > 0.1).map(|k| e.re[k].abs());
        assert!(real0 < 1e-8 && pair.is_some_and(|r| r < 1e-8), "{e:?}");
        // l1 has its pole there, not a zero: no GH within 1e-3 of the ZH on the Hopf curve.
        assert!(
            !hopf
                .specials
                .iter()
                .any(|s| s.label == "GH" && (s.omega - wh).abs() + (s.mu_o - mh).abs() < 1e-3),
            "{:?}",
            hopf.specials
        );
        // The unfolding (Kuznetsov, Sec. 8.5): the Hopf curve is tangent to the fold
        // curve at ZH (it is the parabola beta_1 = -beta_2^2 / theta^2 there). Each curve's
        // chord between its points on either side of the ZH gives its direction there to
        // within the angle between its two half-chords (how much it turns over the chord):
        // the two directions agree within the sum of those turns.
        let dirs = |c: &jeffcott::continuation::codim2::Curve| {
            let i = c.specials.iter().find(|s| s.label == "ZH").unwrap().index;
            let (r, z, q) = (&c.points[i - 1], &c.points[i], &c.points[i + 1]);
            let d = |a: &jeffcott::continuation::codim2::CurvePoint,
                     b: &jeffcott::continuation::codim2::CurvePoint| {
                (b.omega - a.omega).atan2(b.mu_o - a.mu_o)
            };
            (d(r, q), angle(d(r, z), d(z, q)))
        };
        let ((th, turn_h), (tf, turn_f)) = (dirs(&hopf), dirs(&fold));
        eprintln!(
            "directions {th} {tf}: {} within {turn_h} + {turn_f}",
            angle(th, tf)
        );
        assert!(angle(th, tf) <= turn_h + turn_f);
    }
}

#[test]
fn the_compliant_branch_matches_its_own_newton_solve() {
    // The full model's branch (continued from Omega = 1) against forward_whirl's Newton
    // solve from the rigid whirl at the same Omega: two solvers of the same equations.
    let p = fig6(0.1);
    let b = branch(p, EqModel::Full, 1.0, 4.8);
    let mut checked = 0;
    for q in b.points.iter().step_by(9) {
        let pp = Params {
            omega: q.omega,
            ..p
        };
        let rigid = forward_whirl_states(&pp, true);
        let Some(c) = rigid.iter().find_map(|w| {
            compliant_whirl(&pp, w).filter(|c| (c.f_n - q.f_n).abs() < 1e-3 * q.f_n.max(1.0))
        }) else {
            continue;
        };
        // Both converge F to ~1e-10 of kappa-sized terms: F_n = kappa (rho - 1) agrees to
        // 1e-6 relative.
        assert!(
            (c.f_n - q.f_n).abs() < 1e-6 * q.f_n.max(1.0),
            "{} vs {}",
            c.f_n,
            q.f_n
        );
        let e = compliant_stability(&pp, &c).unwrap();
        // Eigenvalues from difference Jacobians with steps ~rho - 1 / 20: the spectral
        // abscissa to 1e-6.
        assert!(
            (e.max_re() - q.max_re).abs() < 1e-6,
            "{} vs {}",
            e.max_re(),
            q.max_re
        );
        checked += 1;
    }
    assert!(checked >= 5, "{checked}");
    // The stator's contact mode: a Hopf point just above Omega = 1 with a frequency near the
    // mode's sqrt(kappa) = 100 (docs/continuation.md's finding); the rigid model has none.
    let contact = b.specials.iter().find(|s| s.label == "HB").unwrap();
    let w = contact.hopf.unwrap().frequency;
    assert!(
        contact.omega > 1.0 && contact.omega < 1.1 && (w / p.kappa.sqrt() - 1.0).abs() < 0.1,
        "{contact:?}"
    );
    // Its l1 (order 1e-5; frequency 100) is at the rounding of the plain difference steps
    // (-4.9e-6 with them, -7.2e-6 with twice them: it read `unresolved` until 2026-12-25);
    // the full model's l1 is now Richardson's from steps times 2 and 4, and it is resolved:
    // supercritical. Against the plain formula with steps 8 and 16 times the default,
    // where the rounding is 500 to 4000 times smaller and this mode's truncation still
    // small (the two agree to 1e-3): within 10 %.
    assert_eq!(contact.criticality.as_deref(), Some("supercritical"));
    let eq = jeffcott::continuation::equilibria::Equilibria::new(
        Params {
            omega: contact.omega,
            ..p
        },
        EqModel::Full,
        EqParam::Omega,
    );
    let z = &b.points[contact.index].z;
    let j = eq.jacobian_z(z, contact.omega).unwrap();
    let f = |x: &[f64], out: &mut [f64]| {
        eq.field_in_contact_at(contact.omega, x, out).unwrap();
    };
    let long: Vec<f64> = [8.0, 16.0]
        .iter()
        .map(|sc| {
            jeffcott::continuation::lyapunov::first_lyapunov(&f, z, &j, w, *sc)
                .unwrap()
                .l1
        })
        .collect();
    let l1 = contact.hopf.unwrap().l1;
    eprintln!("contact mode l1 {l1:e}, plain with long steps {long:?}");
    assert!(long[0] < 0.0 && (long[0] - long[1]).abs() < 1e-2 * long[0].abs());
    assert!(
        (l1 - long[0]).abs() < 0.1 * long[0].abs(),
        "{l1} vs {long:?}"
    );
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation.md"),
    )
    .unwrap();
    let flat = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    let want = format!(
        "`l1 = {l1:.2e}`, **supercritical** (it read `unresolved`), against `{:.3e}` and `{:.3e}`",
        long[0], long[1]
    );
    assert!(
        flat.contains(&want),
        "docs/continuation.md should print {want}"
    );
    for s in b.specials.iter().filter(|s| s.label == "HB").skip(1) {
        assert!(
            matches!(
                s.criticality.as_deref(),
                Some("supercritical" | "subcritical")
            ),
            "{s:?}"
        );
    }
}

/// `max |z - z_eq|` over `[t0, t1]` of the rigid model in the psi frame at `omega`, from
/// `z_eq + amp e` (e the first unit vector), sampled 40 times per unit time.
fn excursion(p: Params, z_eq: &[f64], amp: f64, spans: &[(f64, f64)]) -> Vec<f64> {
    let frame = PsiFrame::new(p).unwrap();
    let mut y0 = z_eq.to_vec();
    y0[0] += amp;
    let t_end = spans.iter().fold(0.0f64, |m, s| m.max(s.1));
    let times: Vec<f64> = (0..=(t_end * 40.0) as usize)
        .map(|k| k as f64 / 40.0)
        .collect();
    let opts = Options {
        rtol: 1e-10,
        atol: 1e-12,
        ..Options::default()
    };
    let sol = integrate(
        &mut Dop853::new(),
        &frame,
        0.0,
        &y0,
        t_end,
        &opts,
        &OutputTimes::Times(times),
        &[],
    )
    .unwrap();
    spans
        .iter()
        .map(|&(a, b)| {
            sol.t
                .iter()
                .zip(&sol.y)
                .filter(|(t, _)| **t >= a && **t <= b)
                .map(|(_, y)| {
                    y.iter()
                        .zip(z_eq)
                        .map(|(u, v)| (u - v).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(0.0, f64::max)
        })
        .collect()
}

#[test]
fn lyapunov_signs_agree_with_direct_simulation() {
    // On the stable side of each Hopf point, at Re(lambda) = alpha < 0, the normal form
    // r' = alpha r + omega l1 r^3 (|z| = r, Kuznetsov's normalisation) has an unstable
    // cycle at r* = sqrt(-alpha / (omega l1)) if l1 > 0 (subcritical) and none if l1 < 0.
    // From r0 = 2 r* (computed with |l1| for either sign) the averaged radius grows like
    // r' = 3 |alpha| r (subcritical) or decays like r' = -5 |alpha| r (supercritical).
    let p = fig6(0.1);
    let b = branch(p, EqModel::Rigid, 1.0, 4.8);
    for s in b.specials.iter().filter(|s| s.label == "HB") {
        let h = s.hopf.unwrap();
        // The stable side: Omega below the first Hopf point, above the second.
        let side = if s.criticality.as_deref() == Some("supercritical") {
            -1.0
        } else {
            1.0
        };
        let omega = s.omega + side * 0.01;
        let q = branch(p, EqModel::Rigid, omega, omega + 1e-3);
        let q = &q.points[0];
        let pp = Params { omega, ..p };
        let alpha = q.max_re;
        assert!(alpha < 0.0, "{omega} is on the stable side");
        let r_star = (-alpha / (h.frequency * h.l1.abs())).sqrt();
        // One time constant 1/|alpha| (a factor e^3 up or e^-5 down in the averaged radius),
        // measured over the first and last 2 periods.
        let period = std::f64::consts::TAU / h.frequency;
        let t = 1.0 / alpha.abs();
        let ex = excursion(
            pp,
            &q.z,
            2.0 * r_star,
            &[(0.0, 2.0 * period), (t - 2.0 * period, t)],
        );
        let grew = ex[1] > ex[0];
        assert_eq!(
            grew,
            h.l1 > 0.0,
            "HB at {}: l1 = {}, excursion {:?}",
            s.omega,
            h.l1,
            ex
        );
    }
}

#[test]
fn the_regularised_law_converges_to_the_exact_one_like_one_over_delta_f() {
    // In forward whirl v_rel = 11 Omega > 0: the exact law is the slip law, and Eq. (20)
    // lowers mu by the factor (2/pi) atan(delta_f v) = 1 - 2/(pi delta_f v) + O(delta_f^-3):
    // the Hopf points move by O(1/delta_f), so a tenfold delta_f divides the distance by 10.
    let mut pe = fig6(0.1);
    pe.friction.sign = SignModel::Exact;
    let exact = hopf_omegas(&branch(pe, EqModel::Rigid, 1.0, 4.8));
    let dist = |delta_f: f64| -> Vec<f64> {
        let mut p = fig6(0.1);
        p.friction.sign = SignModel::Regularised { delta_f };
        let h = hopf_omegas(&branch(p, EqModel::Rigid, 1.0, 4.8));
        assert_eq!(h.len(), exact.len());
        h.iter().zip(&exact).map(|(a, b)| (a - b).abs()).collect()
    };
    let (d4, d5) = (dist(1e4), dist(1e5));
    for (a, b) in d4.iter().zip(&d5) {
        // The ratio is 10 up to the O(1/delta_f) relative correction and the 1e-9 location
        // error over a distance of ~1e-5.
        assert!((a / b - 10.0).abs() < 0.1, "distances {a:e}, {b:e}");
    }
    assert!(matches!(pe.friction.law, FrictionLaw::Coulomb { .. }));
}

#[test]
fn the_compliant_whirls_hopf_points_converge_to_the_rigid_ones_as_kappa_grows() {
    // The compliant stator indents by F_n / kappa; as kappa -> infinity the compliant whirl's
    // lateral/torsional Hopf points become the rigid model's. Tenfold kappa must bring them
    // at least sqrt(10) closer (O(1/kappa) would be 10; O(1/sqrt kappa), the contact mode's
    // frequency scale, sqrt(10)). The first Lyapunov coefficients are normalised in
    // different state spaces, so only their signs compare. The stator's own contact mode
    // (frequency ~ sqrt(kappa) >= 100) has no rigid counterpart and is left out.
    let p = fig6(0.1);
    let slow = |b: &EqBranch| -> Vec<(f64, String)> {
        b.specials
            .iter()
            .filter(|s| s.label == "HB" && s.hopf.is_some_and(|h| h.frequency < 10.0))
            .map(|s| (s.omega, s.criticality.clone().unwrap()))
            .collect()
    };
    let r = slow(&branch(p, EqModel::Rigid, 1.0, 4.8));
    let mut dist = Vec::new();
    for kappa in [1e4, 1e5] {
        let f = slow(&branch(Params { kappa, ..p }, EqModel::Full, 1.0, 4.8));
        assert_eq!(r.len(), f.len(), "kappa {kappa}: {r:?} vs {f:?}");
        for ((_, cr), (_, cf)) in r.iter().zip(&f) {
            assert_eq!(cr, cf);
        }
        dist.push(
            r.iter()
                .zip(&f)
                .map(|(a, b)| (a.0 - b.0).abs())
                .collect::<Vec<f64>>(),
        );
    }
    for (d4, d5) in dist[0].iter().zip(&dist[1]) {
        // Measured: a factor 10.0 (the indentation's O(1/kappa)); the bound admits
        // sqrt(10) so that it tests convergence, not a copied rate.
        assert!(d4 / d5 > 10f64.sqrt(), "{d4:e} -> {d5:e}");
    }
}

#[test]
fn lift_off_and_fold_points_of_branches_are_located_to_1e_8() {
    // LO: continued down in Omega the whirl lifts off on Eq. (22)'s line (derived as in the
    // lift-off-curve test); the branch ends there.
    let p = fig6(0.1);
    let lift_off = eq_22_lift_off(&p);
    let down = branch(p, EqModel::Rigid, 1.0, 0.5);
    let last = down
        .specials
        .iter()
        .find(|s| s.label == "LO")
        .expect("lift-off");
    // Located to 1e-9 in arclength, |dOmega/ds| <= 1.
    assert!(
        (last.omega - lift_off).abs() < 1e-8,
        "{} vs {lift_off}",
        last.omega,
    );
    assert!(down.points.last().unwrap().f_n.abs() < 1e-8);
    // LP: continued in mu_o at Omega = 3 the whirl folds where |A| = 1 (Eq. 24), which
    // maps::boundaries::fold_points polishes to 1e-14 in A.
    let p3 = Params {
        omega: 3.0,
        ..fig6(0.0)
    };
    let b = equilibrium_branch(
        p3,
        EqModel::Rigid,
        EqParam::MuO,
        0.0,
        1.0,
        &Settings::default(),
    )
    .unwrap();
    let lp: Vec<f64> = b
        .specials
        .iter()
        .filter(|s| s.label == "LP")
        .map(|s| s.mu_o)
        .collect();
    let closed = fold_points(&MapBase::new(p3), 3.0);
    assert_eq!(lp.len(), 1, "{lp:?}");
    // At a fold the parameter is quadratic in arclength: the 1e-9 bracket in s gives the
    // parameter to far better than 1e-8.
    assert!(
        closed.iter().any(|f| (f.mu_o - lp[0]).abs() < 1e-8),
        "{lp:?} vs {closed:?}"
    );
}

/// The cusp test's coefficient `a = <p, B(q, q)> / 2` (`degeneracies::fold_quadratic`)
/// against an independent measurement: past a fold of the branch in `Omega` at fixed
/// `mu_o`, the two equilibria are `z0 +- s q + s^2 w + O(s^3)` with
/// `a s^2 + <p, F_Omega> delta = O(s^3)`; solved here by Newton at `Omega0 + delta` from
/// either side, their half distance `s' = |z+ - z-| / 2` gives
/// `a' = -<p, F_Omega> delta / s'^2 = a (1 + O(s^2))` (the odd terms shift both roots
/// alike). Asserted: the error of `a'` falls like `s^2` (ratio 4 from `s = 1e-3` to
/// `5e-4`, within 10 %), and its Richardson extrapolation equals `a` to `1e-6` relative. No `CP`
/// on the Fig. 6 fold curve: `a` keeps its sign along it (oriented point to point).
#[test]
fn the_fold_coefficient_is_how_the_two_equilibria_split_past_the_fold() {
    use jeffcott::continuation::codim2::degeneracies::fold_quadratic;
    use nalgebra::{DMatrix, DVector};
    let p = fig6(0.9);
    let c = run_curve(
        p,
        EqModel::Rigid,
        CurveKind::Fold,
        (4.0, 0.9),
        fig6_box(),
        &Settings::default(),
    )
    .unwrap();
    assert!(c.specials.iter().all(|s| s.label != "CP"));
    let mut checked = 0;
    let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut prev_a: Option<f64> = None;
    for (k, q) in c.points.iter().enumerate() {
        let eq = CurveProblem::new(p, EqModel::Rigid, CurveKind::Fold).at_mu(q.mu_o);
        let field = |w: f64, z: &[f64]| {
            let mut out = vec![0.0; 4];
            eq.field_at(w, z, &mut out).unwrap();
            out
        };
        let j = eq.jacobian_z(&q.z, q.omega).unwrap();
        let r = prev.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice()));
        let (a, nq, np) = fold_quadratic(&j, 4, &q.z, r, |x, out| {
            eq.field_at(q.omega, x, out).map(|_| ())
        })
        .unwrap();
        // The sign of a is p's: with p oriented point to point, it never changes here.
        assert!(
            prev_a.is_none_or(|a0| a0 * a > 0.0),
            "({}, {}): a changes sign",
            q.omega,
            q.mu_o
        );
        prev_a = Some(a);
        prev = Some((nq.clone(), np.clone()));
        if k % 7 != 0 {
            continue;
        }
        let h = 1e-5;
        let (fp, fm) = (field(q.omega + h, &q.z), field(q.omega - h, &q.z));
        let pf: f64 = (0..4).map(|i| np[i] * (fp[i] - fm[i]) / (2.0 * h)).sum();
        let measured = |s: f64| {
            let delta = -a * s * s / pf;
            let w = q.omega + delta;
            let solve = |sign: f64| {
                let mut z: Vec<f64> = (0..4).map(|i| q.z[i] + sign * s * nq[i]).collect();
                for _ in 0..30 {
                    let f = DVector::from_vec(field(w, &z));
                    let jz = DMatrix::from_row_slice(4, 4, &eq.jacobian_z(&z, w).unwrap());
                    let dz = jz.lu().solve(&f).unwrap();
                    z.iter_mut().zip(dz.iter()).for_each(|(a, b)| *a -= b);
                    if dz.norm() < 1e-14 {
                        break;
                    }
                }
                assert!(DVector::from_vec(field(w, &z)).norm() < 1e-12);
                z
            };
            let (zp, zm) = (solve(1.0), solve(-1.0));
            let half: f64 = (0..4).map(|i| (zp[i] - zm[i]).powi(2)).sum::<f64>().sqrt() / 2.0;
            -pf * delta / (half * half)
        };
        let (m1, m2) = (measured(1e-3), measured(5e-4));
        let ratio = (m1 - a) / (m2 - a);
        let extrapolated = (4.0 * m2 - m1) / 3.0;
        assert!(
            (ratio - 4.0).abs() < 0.4 && (extrapolated - a).abs() < 1e-6 * a.abs(),
            "({}, {}): a {a}, from the split {m1} (s 1e-3), {m2} (s 5e-4): ratio {ratio}",
            q.omega,
            q.mu_o
        );
        checked += 1;
    }
    assert!(checked > 10, "{checked} points checked");
}

/// The full model's Hopf curve over the Fig. 6(b) box against the rigid model's, as kappa
/// grows (2500, 5000, 10^4): it has exactly the rigid curve's three `GH` points and its
/// `ZH`, each closer to the rigid one by a factor near 2 for each doubling of kappa (the
/// indentation `F_n / kappa` is the only difference: `O(1/kappa)`; asserted 1.6 to 2.4),
/// and two double Hopf points (`HH`) of the stator's contact mode (near `sqrt(kappa)`)
/// crossing the torsional pair, each located with two pairs of eigenvalues on the
/// imaginary axis, converging like `1/kappa` to the limits docs/continuation.md prints
/// (until 2026-12-25 the curve's pair, the one nearest the axis, switched to the contact
/// pair there, and they were not located). Until then `l1`
/// was differenced with steps shrunk to a fifth of `rho - 1` (the distance to the contact
/// kink), whose rounding `eps |f| / h^3` gave spurious sign changes: 9, 12 and 41 `GH`
/// on these curves (3 genuine). It now differences the field with the contact force continued
/// past lift-off (`equilibria::field_in_contact`), which has the same derivatives at the
/// equilibrium and steps on the unit scale.
#[test]
fn the_full_models_hopf_curve_has_the_rigid_models_gh_points_within_1_over_kappa() {
    let curve = fig6_hopf_curve;
    let labelled = |c: &Curve, l: &str| labelled_points(c, l, false);
    let rigid = curve(EqModel::Rigid, 1e4);
    let targets: Vec<(f64, f64)> = [labelled(&rigid, "GH"), labelled(&rigid, "ZH")].concat();
    assert_eq!(targets.len(), 4, "{targets:?}");
    let mut distances = Vec::new();
    let mut double_hopf = Vec::new();
    for kappa in [2500.0, 5000.0, 1e4] {
        let full = curve(EqModel::Full, kappa);
        let (gh, zh) = (labelled(&full, "GH"), labelled(&full, "ZH"));
        assert_eq!(
            (gh.len(), zh.len()),
            (3, 1),
            "kappa {kappa}: GH {gh:?}, ZH {zh:?}"
        );
        let d = nearest_distances(&targets, &[gh, zh].concat());
        eprintln!("kappa {kappa}: distances {d:?}");
        distances.push(d);
        // Each located HH: the Hopf pair and a second pair on the imaginary axis. (Where
        // the contact pair crosses the axis the Hopf curve's condition, the real part of
        // the pair nearest the axis, may switch to it, so a location there can fail; such
        // an HH is reported with `located: false`, and not asserted here.)
        let hh: Vec<_> = full
            .specials
            .iter()
            .filter(|s| s.label == "HH" && s.located)
            .collect();
        assert_eq!(hh.len(), 2, "kappa {kappa}: {:?}", full.specials);
        let mut at: Vec<(f64, f64)> = hh.iter().map(|s| (s.omega, s.mu_o)).collect();
        at.sort_by(|a, b| a.0.total_cmp(&b.0));
        double_hopf.push(at);
        for s in hh {
            let q = &full.points[s.index];
            let eq = CurveProblem::new(
                Params { kappa, ..fig6(0.1) },
                EqModel::Full,
                CurveKind::Hopf,
            )
            .at_mu(q.mu_o);
            let e = eigenvalues(&eq.jacobian_z(&q.z, q.omega).unwrap(), 6);
            let scale = (0..6).map(|k| e.re[k].hypot(e.im[k])).fold(0.0, f64::max);
            let on_axis: Vec<f64> = (0..6)
                .filter(|&k| e.im[k] > 0.0 && e.re[k].abs() < 1e-8 * scale)
                .map(|k| e.im[k])
                .collect();
            eprintln!(
                "kappa {kappa}: HH ({}, {}) frequencies {on_axis:?}",
                q.omega, q.mu_o
            );
            assert_eq!(on_axis.len(), 2, "{e:?}");
            // The second pair is the stator's contact mode, near sqrt(kappa).
            let contact = on_axis.iter().fold(0.0f64, |a, w| a.max(*w));
            assert!((contact / kappa.sqrt() - 1.0).abs() < 0.05, "{on_axis:?}");
        }
    }
    // The contact mode's own Hopf curve (from its Hopf point just above Omega = 1 at
    // mu_o = 0.1) passes through the same HH points, a second defining system: to 1e-6.
    // Its l1 is of order 1e-6 to 1e-5 and changes by up to 10x between difference steps: no GH on it
    // (the sign changes of such an l1 are not reported, `gh_resolved`).
    let contact = run_curve(
        Params {
            kappa: 1e4,
            ..fig6(0.1)
        },
        EqModel::Full,
        CurveKind::Hopf,
        (1.05, 0.1),
        fig6_box(),
        &Settings::default(),
    )
    .unwrap();
    assert!(
        contact.specials.iter().all(|s| s.label != "GH"),
        "{:?}",
        contact.specials
    );
    let mut met: Vec<(f64, f64)> = labelled(&contact, "HH");
    met.sort_by(|a, b| a.0.total_cmp(&b.0));
    eprintln!("contact curve HH {met:?}, torsional {:?}", double_hopf[2]);
    assert_eq!(met.len(), 2);
    for (a, b) in met.iter().zip(&double_hopf[2]) {
        assert!(
            (a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6,
            "{a:?} {b:?}"
        );
    }
    // The HH points converge too, like 1/kappa (successive differences halve); their
    // limits (Richardson) are in docs/continuation.md.
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation.md"),
    )
    .unwrap();
    for k in 0..2 {
        let h: Vec<(f64, f64)> = double_hopf.iter().map(|v| v[k]).collect();
        let step = |i: usize| (h[i + 1].0 - h[i].0).hypot(h[i + 1].1 - h[i].1);
        let r = step(0) / step(1);
        assert!((1.6..2.4).contains(&r), "HH {k}: {h:?}, ratio {r}");
        let limit = (2.0 * h[2].0 - h[1].0, 2.0 * h[2].1 - h[1].1);
        let printed = format!("`({:.3}, {:.4})`", limit.0, limit.1);
        eprintln!("HH {k} limit {printed}");
        assert!(
            docs.contains(&printed),
            "docs/continuation.md should print {printed}"
        );
    }
    for k in 0..targets.len() {
        for i in 0..2 {
            let r = distances[i][k] / distances[i + 1][k];
            assert!(
                (1.6..2.4).contains(&r),
                "{:?}: kappa doubled, distance ratio {r} ({:?})",
                targets[k],
                distances.iter().map(|d| d[k]).collect::<Vec<_>>()
            );
        }
    }
}

/// The full model's Hopf curve ends where the rigid model's does, on Eq. (22)'s lift-off
/// line, for every `kappa` (2500, 10^4, 4e4, 1.6e5): at `F_n = 0` the stator is not indented and
/// the two models' whirl is the same, so the `LO` lies on the line to `1e-8` whatever
/// `kappa`, and its `mu_o` (where the line meets the curve) tends to the rigid curve's like
/// `1/kappa` (a factor 3.2 to 4.8 per quadrupling asserted), as do the `ZH` and, from
/// 10^4 to 4e4, the `GH` points. Both halves end at a located terminal point (`LO`, the box edge). The
/// full model's lift-off curve (`F_n = 0`, another defining system) is the same line, and
/// its `HB` is the Hopf curve's `LO` to `1e-6`.
/// Until 2026-12-25 neither held: the curve ended next to lift-off with a failed step (the
/// difference steps of the equilibria's Jacobian shrank with `rho - 1` to stay off the
/// contact kink, and their rounding grew), and at `kappa = 4e4` it crept (steps of `3e-5`,
/// its point budget spent on a tenth of the curve: the curve Jacobian's steps were a
/// quarter of the radial scale `1 / kappa` its condition varies on,
/// `codim2::full_step_scale`), and at 10^5 its budget was spent before the `ZH` even
/// then (the tangent predictor: now the parabola, `curved_predictor`).
#[test]
fn the_full_models_hopf_curve_ends_on_eq_22s_lift_off_line_for_every_kappa() {
    use jeffcott::continuation::EndReason;
    let p = fig6(0.1);
    let lift_off = eq_22_lift_off(&p);
    let curve = fig6_hopf_curve;
    let at = |c: &Curve, l: &str| labelled_points(c, l, true);
    let rigid = curve(EqModel::Rigid, 1e4);
    let rigid_lo = at(&rigid, "LO")[0];
    let targets = [at(&rigid, "GH"), at(&rigid, "ZH")].concat();
    let mut lo_distance = Vec::new();
    let mut gh_zh = Vec::new();
    let mut points = Vec::new();
    for kappa in [2500.0, 1e4, 4e4, 1.6e5] {
        let full = curve(EqModel::Full, kappa);
        points.push(full.points.len().to_string());
        assert!(
            full.ends
                .iter()
                .all(|e| matches!(e, EndReason::Terminal { .. })),
            "kappa {kappa}: {:?}",
            full.ends
        );
        let lo = at(&full, "LO");
        assert_eq!(lo.len(), 1, "kappa {kappa}: {:?}", full.specials);
        let end = full.points.iter().find(|q| q.label == "LO").unwrap();
        eprintln!(
            "kappa {kappa}: {} points, LO {:?} F_n {:e}",
            full.points.len(),
            lo[0],
            end.f_n
        );
        assert!(end.f_n.abs() < 1e-6, "{}", end.f_n);
        assert!(
            (lo[0].0 - lift_off).abs() < 1e-8,
            "kappa {kappa}: {} vs {lift_off}",
            lo[0].0
        );
        // A second defining system: the full model's lift-off curve (F_n = 0) is the same
        // line, and its HB is where it meets the Hopf curve.
        let lift = run_curve(
            Params { kappa, ..p },
            EqModel::Full,
            CurveKind::LiftOff,
            (1.0, 0.1),
            fig6_box(),
            &Settings::default(),
        )
        .unwrap();
        assert!(lift
            .points
            .iter()
            .all(|q| (q.omega - lift_off).abs() < 1e-8));
        let hb = at(&lift, "HB")
            .into_iter()
            .min_by(|a, b| (a.1 - lo[0].1).abs().total_cmp(&(b.1 - lo[0].1).abs()))
            .unwrap();
        eprintln!("kappa {kappa}: lift-off curve HB {hb:?}");
        assert!((hb.1 - lo[0].1).abs() < 1e-6, "{hb:?} vs {:?}", lo[0]);
        lo_distance.push((lo[0].1 - rigid_lo.1).abs());
        let found = [at(&full, "GH"), at(&full, "ZH")].concat();
        gh_zh.push(nearest_distances(&targets, &found));
    }
    eprintln!("LO mu_o distances {lo_distance:?}; GH, ZH distances {gh_zh:?}");
    for i in 0..3 {
        let r = lo_distance[i] / lo_distance[i + 1];
        assert!((3.2..4.8).contains(&r), "LO: {lo_distance:?}");
    }
    // docs/continuation.md prints the points, the GH distances at 1.6e5 and the ratios.
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation.md"),
    )
    .unwrap();
    let flat = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    let gh_last = &gh_zh[3][..targets.len() - 1];
    let (near, far) = gh_last
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), d| (a.min(*d), b.max(*d)));
    let ratios: Vec<String> = (0..gh_last.len())
        .map(|k| format!("{:.1}", gh_zh[2][k] / gh_zh[3][k]))
        .collect();
    for want in [
        format!("1.6e5: {} (10^4", points.join(", ")),
        format!("{near:.0e} to {far:.0e} from the rigid ones"),
        format!("ratios {})", ratios.join(", ")),
    ] {
        assert!(
            flat.contains(&want),
            "docs/continuation.md should print {want}"
        );
    }
    // GH from 10^4 to 4e4 (to 1.6e5 their moves, 6e-5 to 7e-4, are within the reach of
    // l1's difference error, which grows like kappa: ratios 3.0, 3.4, 4.4 found); the ZH
    // (det F_z = 0, no l1) to 1.6e5. `targets` is the three GH, then the ZH.
    let last = targets.len() - 1;
    for k in 0..targets.len() {
        for i in 1..if k == last { 3 } else { 2 } {
            let r = gh_zh[i][k] / gh_zh[i + 1][k];
            assert!((3.2..4.8).contains(&r), "{:?}: {gh_zh:?}", targets[k]);
        }
    }
}

/// The full model's fold curve (`det F_z` over its rows' norms, since 2026-12-25: the
/// plain determinant is `kappa`-sized and Newton could not bring it below `1e-9` at the
/// start) against two independent references: its `ZH` is the `ZH` of the full model's
/// Hopf curve (two defining systems) to `1e-6`, and the curve tends to the rigid model's
/// closed-form fold edge (Eq. 24's `|A| = 1`, `fold_points`) like `1/kappa`: the largest
/// `mu_o` distance over the curve falls by a factor near 4 from `kappa` 2500 to 10^4
/// (asserted 3.2 to 4.8).
#[test]
fn the_full_models_fold_curve_meets_its_hopf_curve_and_tends_to_eq_24s_edge() {
    let mut worst = Vec::new();
    for kappa in [2500.0, 1e4] {
        let p = Params { kappa, ..fig6(0.9) };
        let run = |kind: CurveKind, from: (f64, f64)| {
            run_curve(
                p,
                EqModel::Full,
                kind,
                from,
                fig6_box(),
                &Settings::default(),
            )
            .unwrap()
        };
        let fold = run(CurveKind::Fold, (4.0, 0.9));
        let hopf = run(CurveKind::Hopf, (2.0653, 0.1));
        let zh = |c: &jeffcott::continuation::codim2::Curve| {
            let s: Vec<_> = c.specials.iter().filter(|s| s.label == "ZH").collect();
            assert_eq!(s.len(), 1, "{:?}", c.specials);
            (s[0].omega, s[0].mu_o)
        };
        let (a, b) = (zh(&fold), zh(&hopf));
        eprintln!("kappa {kappa}: ZH fold {a:?}, Hopf {b:?}");
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6);
        let base = MapBase::new(p);
        let d = fold
            .points
            .iter()
            .map(|q| {
                fold_points(&base, q.omega)
                    .iter()
                    .map(|f| (f.mu_o - q.mu_o).abs())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        eprintln!("kappa {kappa}: largest distance to Eq. 24's edge {d:e}");
        worst.push(d);
    }
    let r = worst[0] / worst[1];
    assert!((3.2..4.8).contains(&r), "{worst:?}: ratio {r}");
    let docs = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/continuation.md"),
    )
    .unwrap();
    let flat = docs.split_whitespace().collect::<Vec<_>>().join(" ");
    let printed = format!("`{:.1e}` at 2500, `{:.1e}` at 10^4", worst[0], worst[1]);
    assert!(
        flat.contains(&printed),
        "docs/continuation.md should print {printed}"
    );
}
