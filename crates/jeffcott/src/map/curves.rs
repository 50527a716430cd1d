//! The boundary curves of a map, from its parameters and its [`MapDigest`]:
//!
//! - forward-whirl and forward-whirl-torsion: the lift-off lines `F_n = 0` (closed form,
//!   [`crate::maps::boundaries::lift_off_lines`], each checked for whether it bounds the
//!   stable root) and the fold `|A| = 1` of Eq. (24), sampled four times finer than the grid
//!   (at least 801 samples); for the cubic law with `mu_m = mu_o / r`, the fold against
//!   `mu_m` and Coulomb's fold for comparison;
//! - forward-whirl-torsion: the Hopf boundary `max Re lambda = 0` bisected to 1e-10 between
//!   neighbouring cells of each Omega column where both have `F_n > 0` and the sign changes,
//!   and the Hopf curves continued in `(Omega, mu_o)` through those points
//!   ([`crate::continuation::codim2::curves_through`]), each point flagged by whether it
//!   bounds the primary root ([`crate::maps::torsion::on_primary_hopf`]);
//! - backward-whirl-bound and backward-whirl: Eq. (28) in both mass conventions; for
//!   backward-whirl also, per `mu_o` row, the lower boundary of contact and of pure stick.
//!
//! [`MapCurves::named`] lists every curve in the order of `curves.csv`.

use super::cells::MapKind;
use super::digest::MapDigest;
use super::MapRequest;
use crate::continuation::codim2::{curves_through, CurveKind, ParamBox};
use crate::maps::backward_whirl::{omega_stick, BarthaMass};
use crate::maps::boundaries::{fold_points, lift_off_lines, lift_off_on_stable_root, LiftOffLine};
use crate::maps::torsion::{hopf_boundary, on_primary_hopf};
use crate::maps::{GridAxis, LawFamily, MapBase, MuM};
use serde::Serialize;

/// Points `(Omega, mu_o)` of a curve with its name in `curves.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curve {
    /// `fold`, `lift-off-stable-root`, `hopf`, `bartha-rotor-mass`, ...
    pub name: &'static str,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

/// A lift-off line and whether it bounds the stable root.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LiftOff {
    /// The line.
    pub line: LiftOffLine,
    /// Grid `mu_o` values at which the root with `F_n = 0` there is the stable one.
    pub on_stable_root: usize,
    /// Grid `mu_o` values checked (those with roots).
    pub checked: usize,
}

/// The fold of Eq. (24), sampled in Omega.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FoldSamples {
    /// The sample drive speeds.
    pub omega: Vec<f64>,
    /// `mu_o` where `A = +1` at each sample (the last found; NaN for none).
    pub upper: Vec<f64>,
    /// `mu_o` where `A = -1` at each sample (NaN for none).
    pub lower: Vec<f64>,
    /// Every point with `A = +1`.
    pub upper_points: Vec<(f64, f64)>,
    /// Every point with `A = -1`.
    pub lower_points: Vec<(f64, f64)>,
    /// Largest `|A - sign|` after polishing.
    pub max_residual: f64,
    /// `mu_o` of the `A = +1` points at `Omega = 2`.
    pub mu_o_at_omega_2: Vec<f64>,
    /// Cubic law with `mu_m = mu_o / ratio`: the ratio (the fold against `mu_m` is
    /// `upper / ratio`).
    pub as_mu_m_ratio: Option<f64>,
    /// With `as_mu_m_ratio`: Coulomb's `A = +1` at each sample (NaN for none); else empty.
    pub coulomb_upper: Vec<f64>,
}

/// The lift-off lines and the fold of the forward-whirl maps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WhirlCurves {
    /// Lift-off lines.
    pub lift_off: Vec<LiftOff>,
    /// The fold.
    pub fold: FoldSamples,
}

/// A Hopf curve continued through the bisected points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HopfCurve {
    /// Its points `(Omega, mu_o)`.
    pub points: Vec<(f64, f64)>,
    /// Per point: whether it bounds the primary root (tolerance 1e-6 on its
    /// `max Re lambda`: the points are solved to 1e-10, and the primary root's abscissa off
    /// its boundary is far larger).
    pub on_primary: Vec<bool>,
}

/// Every boundary curve of a map.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MapCurves {
    /// Every curve, in the order of `curves.csv`.
    pub named: Vec<Curve>,
    /// forward-whirl kinds: lift-off lines and the fold, with their diagnostics.
    pub whirl: Option<WhirlCurves>,
    /// forward-whirl-torsion: the bisected Hopf points.
    pub hopf_points: Vec<(f64, f64)>,
    /// forward-whirl-torsion: the continued Hopf curves.
    pub hopf_continued: Vec<HopfCurve>,
    /// forward-whirl-torsion: the grazing curves (`min F_n = 0`) of the cycles born on the
    /// primary Hopf curve, continued in `(Omega, mu_o)` (issue 12, item 7).
    pub grazing_continued: Vec<Vec<(f64, f64)>>,
    /// backward kinds: Eq. (28) with the rotor mass and with the total mass.
    pub bartha: Option<(Vec<(f64, f64)>, Vec<(f64, f64)>)>,
}

impl MapCurves {
    /// The curves of a map (see the module doc); `d` holds its cells.
    pub fn compute(req: &MapRequest, d: &MapDigest) -> MapCurves {
        let mut c = MapCurves::default();
        match req.kind {
            MapKind::ForwardWhirl => {
                let w = whirl_curves(&req.base, &req.omega, &req.mu_o);
                c.named = whirl_named(&w, req.mu_o[0], req.mu_o[req.mu_o.len() - 1]);
                c.whirl = Some(w);
            }
            MapKind::ForwardWhirlTorsion => {
                let w = whirl_curves(&req.base, &req.omega, &req.mu_o);
                c.named = whirl_named(&w, req.mu_o[0], req.mu_o[req.mu_o.len() - 1]);
                c.whirl = Some(w);
                c.hopf_points = hopf_points(&req.base, &req.omega, &req.mu_o, d);
                c.hopf_continued = hopf_curves(&req.base, &req.omega, &req.mu_o, &c.hopf_points);
                c.named.push(Curve {
                    name: "hopf",
                    points: c.hopf_points.clone(),
                });
                for h in &c.hopf_continued {
                    c.named.push(Curve {
                        name: "hopf-continued",
                        points: h.points.clone(),
                    });
                }
                // The cycles' grazing curves belong to the limit-cycle decision: a map
                // without it (`--no-limit-cycles`) does not pay for them (seconds, serial).
                let seeds: Vec<(f64, f64)> = if req.torsion.limit_cycles {
                    c.hopf_continued
                        .iter()
                        .flat_map(|h| primary_seeds(h, 4))
                        .collect()
                } else {
                    Vec::new()
                };
                c.grazing_continued = grazing_curves(&req.base, &req.omega, &req.mu_o, &seeds);
                for g in &c.grazing_continued {
                    c.named.push(Curve {
                        name: "grazing-continued",
                        points: g.clone(),
                    });
                }
            }
            MapKind::BackwardWhirlBound => {
                let n = req.mu_o.len();
                let (a, b) = (req.mu_o[0], req.mu_o[n - 1]);
                let mus = if n > 1 {
                    GridAxis::new(a, b, n.max(400))
                        .map_or_else(|_| req.mu_o.clone(), |x| x.values())
                } else {
                    req.mu_o.clone()
                };
                let (r, t) = bartha(req, &mus);
                c.named = vec![
                    Curve {
                        name: "bartha-rotor-mass",
                        points: r.clone(),
                    },
                    Curve {
                        name: "bartha-total-mass",
                        points: t.clone(),
                    },
                ];
                c.bartha = Some((r, t));
            }
            MapKind::BackwardWhirl => {
                let (r, t) = bartha(req, &req.mu_o);
                let (contact, stick) = backward_boundaries(&req.omega, &req.mu_o, d);
                c.named = vec![
                    Curve {
                        name: "bartha-rotor-mass",
                        points: r.clone(),
                    },
                    Curve {
                        name: "bartha-total-mass",
                        points: t.clone(),
                    },
                    Curve {
                        name: "contact-lower-boundary",
                        points: contact,
                    },
                    Curve {
                        name: "pure-stick-lower-boundary",
                        points: stick,
                    },
                ];
                c.bartha = Some((r, t));
            }
        }
        c
    }

    /// The curve named `name` (the first, if several).
    pub fn get(&self, name: &str) -> Option<&Curve> {
        self.named.iter().find(|c| c.name == name)
    }
}

/// Eq. (28) at each `mu_o` in both conventions (finite points only).
fn bartha(req: &MapRequest, mus: &[f64]) -> (Vec<(f64, f64)>, Vec<(f64, f64)>) {
    let p = req.base.params;
    let curve = |m: BarthaMass| -> Vec<(f64, f64)> {
        mus.iter()
            .map(|&mu| {
                (
                    omega_stick(p.zeta_b, p.r_over_delta, req.mass_ratio, m, mu),
                    mu,
                )
            })
            .filter(|q| q.0.is_finite())
            .collect()
    };
    (curve(BarthaMass::Rotor), curve(BarthaMass::Total))
}

/// Per `mu_o` row: the smallest `Omega` whose cell is in contact (not lift-off, not
/// failed), and the smallest `Omega` from which every larger cell is pure stick.
fn backward_boundaries(
    omega: &[f64],
    mu_o: &[f64],
    d: &MapDigest,
) -> (Vec<(f64, f64)>, Vec<(f64, f64)>) {
    let names = d.region_names();
    let nx = omega.len();
    let mut contact = Vec::new();
    let mut stick = Vec::new();
    for (j, &mu) in mu_o.iter().enumerate() {
        let row = &d.region[j * nx..(j + 1) * nx];
        let name = |i: usize| names[row[i] as usize];
        if let Some(i) = (0..nx).find(|&i| name(i) != "lift-off" && name(i) != "error") {
            contact.push((omega[i], mu));
        }
        let mut i0 = None;
        for i in (0..nx).rev() {
            if name(i) == "pure-stick" {
                i0 = Some(i);
            } else {
                break;
            }
        }
        if let Some(i) = i0 {
            stick.push((omega[i], mu));
        }
    }
    (contact, stick)
}

/// The Hopf boundary bisected between neighbouring cells of each Omega column.
fn hopf_points(base: &MapBase, omega: &[f64], mu_o: &[f64], d: &MapDigest) -> Vec<(f64, f64)> {
    let (nx, ny) = (omega.len(), mu_o.len());
    let mut hopf = Vec::new();
    for (i, &w) in omega.iter().enumerate() {
        for j in 0..ny.saturating_sub(1) {
            let (k0, k1) = (j * nx + i, (j + 1) * nx + i);
            if let (Some(a0), Some(a1)) = (d.hopf_re[k0], d.hopf_re[k1]) {
                if (a0 < 0.0) != (a1 < 0.0) {
                    if let Some(m) = hopf_boundary(base, w, mu_o[j], mu_o[j + 1], 1e-10) {
                        hopf.push((w, m));
                    }
                }
            }
        }
    }
    hopf
}

/// The Hopf curves of the rigid model through the bisected points `seeds`, inside the
/// grid's box (a seed farther than two cells from the curves so far starts a new one; at
/// most 8 curves).
fn hopf_curves(
    base: &MapBase,
    omega: &[f64],
    mu_o: &[f64],
    seeds: &[(f64, f64)],
) -> Vec<HopfCurve> {
    let Some(&(w, m)) = seeds.first() else {
        return Vec::new();
    };
    let (a, b) = (omega[0], omega[omega.len() - 1]);
    let (c, d) = (mu_o[0], mu_o[mu_o.len() - 1]);
    let bounds = ParamBox {
        omega: (a.min(b), a.max(b)),
        mu_o: (c.min(d), c.max(d)),
    };
    let cell = 1.0 / (omega.len().min(mu_o.len()).max(2) - 1) as f64;
    curves_through(
        base.at(w, m),
        crate::continuation::equilibria::EqModel::Rigid,
        CurveKind::Hopf,
        seeds,
        bounds,
        &crate::continuation::Settings::default(),
        2.0 * cell,
        8,
    )
    .into_iter()
    .map(|hc| HopfCurve {
        on_primary: hc
            .points
            .iter()
            .map(|p| on_primary_hopf(base, p.omega, p.mu_o, 1e-6))
            .collect(),
        points: hc.points.iter().map(|p| (p.omega, p.mu_o)).collect(),
    })
    .collect()
}

/// Up to `n` points of the Hopf curve `hc` where it bounds the primary root, evenly spread
/// over those points, the curve's ends left out.
fn primary_seeds(hc: &HopfCurve, n: usize) -> Vec<(f64, f64)> {
    let on = &hc.on_primary;
    let idx: Vec<usize> = (1..on.len().saturating_sub(1)).filter(|&i| on[i]).collect();
    if idx.is_empty() {
        return Vec::new();
    }
    let k = n.min(idx.len());
    (0..k)
        .map(|j| hc.points[idx[(2 * j + 1) * idx.len() / (2 * k)]])
        .collect()
}

/// The grazing curves of the cycles born at `seeds` (points of the primary Hopf curve),
/// continued inside the grid's box (`continuation::codim2::cycles::grazing_curves_from_hopf`;
/// a grazing point within two cells of a curve found already starts no new one).
fn grazing_curves(
    base: &MapBase,
    omega: &[f64],
    mu_o: &[f64],
    seeds: &[(f64, f64)],
) -> Vec<Vec<(f64, f64)>> {
    use crate::continuation::codim2::cycles::{cycle_curve_settings, grazing_curves_from_hopf};
    let Some(&(w, m)) = seeds.first() else {
        return Vec::new();
    };
    let (a, b) = (omega[0], omega[omega.len() - 1]);
    let (c, d) = (mu_o[0], mu_o[mu_o.len() - 1]);
    let bounds = ParamBox {
        omega: (a.min(b), a.max(b)),
        mu_o: (c.min(d), c.max(d)),
    };
    let cell = 1.0 / (omega.len().min(mu_o.len()).max(2) - 1) as f64;
    grazing_curves_from_hopf(
        base.at(w, m),
        seeds,
        bounds,
        &cycle_curve_settings(),
        2.0 * cell,
        4,
    )
    .into_iter()
    .map(|g| g.points.iter().map(|p| (p.omega, p.mu_o)).collect())
    .collect()
}

/// The lift-off lines and the fold of Eq. (24) over the grid's box.
fn whirl_curves(base: &MapBase, omega: &[f64], mus: &[f64]) -> WhirlCurves {
    let p = &base.params;
    let lift_off = lift_off_lines(p.zeta_b, p.m_b)
        .into_iter()
        .map(|l| {
            let on: Vec<bool> = mus
                .iter()
                .filter_map(|&m| lift_off_on_stable_root(base, l.omega, m))
                .collect();
            LiftOff {
                line: l,
                on_stable_root: on.iter().filter(|b| **b).count(),
                checked: on.len(),
            }
        })
        .collect();
    WhirlCurves {
        lift_off,
        fold: fold_samples(base, omega),
    }
}

fn fold_samples(base: &MapBase, omega: &[f64]) -> FoldSamples {
    let (w0, w1) = (omega[0], omega[omega.len() - 1]);
    let n = (omega.len() * 4).max(801);
    let ws = GridAxis::new(w0, w1, if w1 > w0 { n } else { 1 })
        .map_or_else(|_| omega.to_vec(), |ax| ax.values());
    let mut f = FoldSamples {
        omega: ws.clone(),
        upper: Vec::with_capacity(ws.len()),
        lower: Vec::with_capacity(ws.len()),
        upper_points: Vec::new(),
        lower_points: Vec::new(),
        max_residual: 0.0,
        mu_o_at_omega_2: fold_points(base, 2.0)
            .iter()
            .filter(|q| q.sign > 0.0)
            .map(|q| q.mu_o)
            .collect(),
        as_mu_m_ratio: None,
        coulomb_upper: Vec::new(),
    };
    for &w in &ws {
        let (mut u, mut l) = (f64::NAN, f64::NAN);
        for fp in fold_points(base, w) {
            f.max_residual = f.max_residual.max(fp.residual);
            if fp.sign > 0.0 {
                f.upper_points.push((w, fp.mu_o));
                u = fp.mu_o;
            } else {
                f.lower_points.push((w, fp.mu_o));
                l = fp.mu_o;
            }
        }
        f.upper.push(u);
        f.lower.push(l);
    }
    if let LawFamily::Cubic {
        mu_m: MuM::Ratio(r),
        ..
    } = base.family
    {
        f.as_mu_m_ratio = Some(r);
        let coul = MapBase {
            family: LawFamily::Coulomb,
            ..*base
        };
        f.coulomb_upper = ws
            .iter()
            .map(|&w| {
                fold_points(&coul, w)
                    .iter()
                    .find(|q| q.sign > 0.0)
                    .map_or(f64::NAN, |q| q.mu_o)
            })
            .collect();
    }
    f
}

/// The named curves of [`WhirlCurves`], in the order of `curves.csv`: the lift-off lines
/// (vertical, from `m0` to `m1`), for the cubic law with `mu_m = mu_o / r` `fold-as-mu-m`
/// and `fold-coulomb`, then `fold` and `fold-lower`.
fn whirl_named(w: &WhirlCurves, m0: f64, m1: f64) -> Vec<Curve> {
    let mut v: Vec<Curve> = w
        .lift_off
        .iter()
        .map(|l| Curve {
            name: if l.on_stable_root > 0 {
                "lift-off-stable-root"
            } else {
                "lift-off-saddle-root"
            },
            points: vec![(l.line.omega, m0), (l.line.omega, m1)],
        })
        .collect();
    let f = &w.fold;
    if let Some(r) = f.as_mu_m_ratio {
        v.push(Curve {
            name: "fold-as-mu-m",
            points: f.upper_points.iter().map(|&(w, m)| (w, m / r)).collect(),
        });
        v.push(Curve {
            name: "fold-coulomb",
            points: f
                .omega
                .iter()
                .copied()
                .zip(f.coulomb_upper.iter().copied())
                .filter(|p| p.1.is_finite())
                .collect(),
        });
    }
    v.push(Curve {
        name: "fold",
        points: f.upper_points.clone(),
    });
    v.push(Curve {
        name: "fold-lower",
        points: f.lower_points.clone(),
    });
    v
}
