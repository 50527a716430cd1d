//! Branches of forward whirl as equilibria, continued in `Omega` or `mu_o`:
//!
//! - **rigid**: the rigid-contact model with torsion in `z = [psi, theta, gamma', theta']`
//!   (`crate::dynamics::frame`), whose equilibria are the forward whirl of Eqs. (29)-(30)
//!   (`psi' = Omega - gamma' + theta' = 0` and the accelerations of Eqs. 12-14 zero);
//! - **full**: the full model in the frame rotating at `Omega`,
//!   `z = [u, v, theta, u', v', theta']` (the compliant whirl, Fig. 4's contact mode).
//!
//! Eigenvalues of `F_z` at every point; test functions `LP` (the tangent's parameter
//! component), `HB` (`prod_{i<j} (lambda_i + lambda_j)`, the determinant of the bialternate
//! product `2 A (.) I`, zero at a Hopf point or a neutral saddle; only a zero with a complex
//! critical pair is kept) and `LO` (the equilibrium's `F_n`; terminal: the contact branch
//! ends).
//!
//! **Friction.** In forward whirl `v_rel = Omega (R/delta + 1) > 0`: the rotor slips, so the
//! exact law's sign is constant and `mu` is the slip law `mu_slip(v_scale v_rel)` (Eqs.
//! 18-19). With [`crate::SignModel::Exact`] that is what the residual uses, and a point
//! with `v_rel <= 0` is outside the domain; with the regularised sign (Eq. 20) the residual
//! uses `mu(v) = mu_slip(v) (2/pi) atan(delta_f v)`, the law as configured: `mu` lower by the
//! relative `2/(pi delta_f v)` (3e-8 at `delta_f = 1e8`, `Omega = 2`), and the branch and
//! its special points move by as much (tested: the distance falls like `1/delta_f`).
//!
use super::arclength::{continue_branch, Branch, EndReason, Point, Settings, Start, TestFunctions};
use super::lyapunov::{first_lyapunov, HopfCoefficient};
use super::problem::{ContinuationError, ContinuationProblem};
use crate::forward_whirl::{compliant_whirl, rotating_frame};
use crate::maps::torsion::{torsion_cell, TorsionOptions};
use crate::maps::MapBase;
use crate::model::{ContactModel, FullModel, RigidContactModel};
use crate::params::Params;
use crate::stability::{eigenvalues, Eigen};
use crate::SignModel;
use serde::{Deserialize, Serialize};

/// Which model's forward whirl.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EqModel {
    /// Rigid contact with torsion (4 states).
    Rigid,
    /// The full model with a compliant stator (6 states).
    Full,
}

/// The continuation parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EqParam {
    /// The drive speed `Omega`.
    Omega,
    /// The zero-speed friction coefficient `mu_o` (the law follows as in the maps).
    MuO,
}

/// The forward-whirl equilibrium problem at fixed parameters but one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibria {
    /// Everything but `(Omega, mu_o)`, and the law family.
    pub base: MapBase,
    /// Which model.
    pub model: EqModel,
    /// Which parameter is continued.
    pub param: EqParam,
    /// The value of the other of `(Omega, mu_o)`.
    pub other: f64,
}

impl Equilibria {
    /// The problem at `params` (its `omega` or `mu_o`, whichever is not continued, is held).
    pub fn new(params: Params, model: EqModel, param: EqParam) -> Self {
        let other = match param {
            EqParam::Omega => params.mu_o(),
            EqParam::MuO => params.omega,
        };
        Equilibria {
            base: MapBase::new(params),
            model,
            param,
            other,
        }
    }

    /// `(Omega, mu_o)` at parameter value `p`.
    pub fn omega_mu(&self, p: f64) -> (f64, f64) {
        match self.param {
            EqParam::Omega => (p, self.other),
            EqParam::MuO => (self.other, p),
        }
    }

    /// The model parameters at `p`.
    pub fn params_at(&self, p: f64) -> Params {
        let (w, m) = self.omega_mu(p);
        self.base.at(w, m)
    }

    /// Number of states.
    pub fn states(&self) -> usize {
        match self.model {
            EqModel::Rigid => 4,
            EqModel::Full => 6,
        }
    }

    /// The vector field at `z` for parameter value `p` into `out`; returns the signed
    /// normal force (`kappa (rho - 1)` for the full model, negative off contact).
    ///
    /// Below `mu_o = 0` the field is continued oddly in `mu_o` (the Coulomb law and the
    /// cubic law with `mu_m` in a fixed ratio to `mu_o` are homogeneous of degree 1 in
    /// `mu_o`): `mu(v; -mu_o) = -mu(v; mu_o)`. That has no physical meaning; it lets a
    /// curve cross the box edge `mu_o = 0`, so that the edge is located like any other zero.
    pub fn field_at(&self, p: f64, z: &[f64], out: &mut [f64]) -> Result<f64, ContinuationError> {
        let (par, sign) = self.signed_params(p);
        field(self.model, &par, sign, z, out)
    }

    /// [`Equilibria::field_at`] with the contact force continued analytically past lift-off
    /// ([`field_in_contact`]): the same field wherever `rho > 1`, smooth across `rho = 1`.
    pub fn field_in_contact_at(
        &self,
        p: f64,
        z: &[f64],
        out: &mut [f64],
    ) -> Result<f64, ContinuationError> {
        let (par, sign) = self.signed_params(p);
        field_in_contact(self.model, &par, sign, z, out)
    }

    /// The parameters at `p` and the sign of `mu` (the odd continuation below `mu_o = 0`,
    /// [`Equilibria::field_at`]).
    fn signed_params(&self, p: f64) -> (Params, f64) {
        let (w, m) = self.omega_mu(p);
        let odd = matches!(
            self.base.family,
            crate::maps::LawFamily::Coulomb
                | crate::maps::LawFamily::Cubic {
                    mu_m: crate::maps::MuM::Ratio(_),
                    ..
                }
        );
        if m < 0.0 && odd {
            (self.base.at(w, -m), -1.0)
        } else {
            (self.base.at(w, m), 1.0)
        }
    }

    /// The closed-form primary forward whirl (Eqs. 29-30, `maps::torsion`'s primary root)
    /// at `p`, as a state; for the full model polished by `compliant_whirl`.
    pub fn closed_form_start(&self, p: f64) -> Result<Vec<f64>, ContinuationError> {
        let (w, m) = self.omega_mu(p);
        let opt = TorsionOptions {
            limit_cycles: false,
            compliant: false,
            ..TorsionOptions::default()
        };
        let cell = torsion_cell(&self.base, w, m, &opt)
            .map_err(|e| ContinuationError::Domain(e.to_string()))?;
        let root = cell.primary_root().ok_or_else(|| {
            ContinuationError::Domain(format!(
                "no forward whirl at omega = {w}, mu_o = {m} (Eq. 24: |A| = {:.4} > 1)",
                cell.arg.abs()
            ))
        })?;
        let fw = root.whirl;
        if fw.f_n <= 0.0 {
            return Err(ContinuationError::Domain(format!(
                "the forward whirl at omega = {w}, mu_o = {m} has lifted off (F_n = {:.4})",
                fw.f_n
            )));
        }
        match self.model {
            EqModel::Rigid => Ok(vec![fw.psi, fw.theta_o, w, 0.0]),
            EqModel::Full => {
                let par = self.params_at(p);
                let c = compliant_whirl(&par, &fw).ok_or_else(|| {
                    ContinuationError::Domain(format!(
                        "no compliant whirl in contact at omega = {w}, mu_o = {m}"
                    ))
                })?;
                let (s, co) = c.gamma_o.sin_cos();
                Ok(vec![c.rho_o * co, c.rho_o * s, c.theta_o, 0.0, 0.0, 0.0])
            }
        }
    }

    /// `F_z` at `(z, p)`, row-major, by central differences (steps `eps^(1/3) max(|x|, 1)`):
    /// of the full model's field with the contact force continued past lift-off
    /// ([`field_in_contact`]; see [`Equilibria`]'s residual), which has no kink.
    pub fn jacobian_z(&self, z: &[f64], p: f64) -> Result<Vec<f64>, ContinuationError> {
        let n = self.states();
        let (mut ju, mut jp) = (vec![0.0; n * n], vec![0.0; n]);
        self.jacobian(z, p, &mut ju, &mut jp)?;
        Ok(ju)
    }

    /// Observables of a state: `(gamma_o, theta_o, F_n)`.
    pub fn observe(&self, z: &[f64], p: f64) -> Result<(f64, f64, f64), ContinuationError> {
        let mut out = vec![0.0; self.states()];
        let f_n = self.field_at(p, z, &mut out)?;
        let gamma_o = match self.model {
            EqModel::Rigid => z[1] - z[0],
            EqModel::Full => z[1].atan2(z[0]),
        };
        let theta_o = match self.model {
            EqModel::Rigid => z[1],
            EqModel::Full => z[2],
        };
        Ok((wrap(gamma_o), theta_o, f_n))
    }
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let w = a.rem_euclid(t);
    if w > std::f64::consts::PI {
        w - t
    } else {
        w
    }
}

/// The friction coefficient at slip speed `v_rel` as documented in the module: the slip law
/// for the exact sign (outside the domain unless `v_rel > 0`), the law as configured else.
fn mu_of(par: &Params, v_rel: f64) -> Result<f64, ContinuationError> {
    match par.friction.sign {
        SignModel::Exact if v_rel <= 0.0 => Err(ContinuationError::Domain(format!(
            "v_rel = {v_rel} <= 0: forward whirl needs slip for the exact law"
        ))),
        SignModel::Exact => Ok(par.friction.law.mu_slip(par.v_scale * v_rel)),
        SignModel::Regularised { .. } => Ok(par.mu_at(v_rel)),
    }
}

/// The field of `model` at `z` for parameters `par`, the friction coefficient multiplied by
/// `sign` (see [`Equilibria::field_at`]); returns the signed normal force.
pub fn field(
    model: EqModel,
    par: &Params,
    sign: f64,
    z: &[f64],
    out: &mut [f64],
) -> Result<f64, ContinuationError> {
    let domain = |e: crate::ParamError| ContinuationError::Domain(e.to_string());
    match model {
        EqModel::Rigid => {
            let m = RigidContactModel::new(*par).map_err(domain)?;
            let y = [z[1] - z[0], z[1], z[2], z[3]];
            let mu = sign * mu_of(par, m.v_rel(&y))?;
            let f_n = m.rhs_mu(0.0, &y, mu, out);
            out[0] = par.omega - z[2] + z[3];
            Ok(f_n)
        }
        EqModel::Full => rotating_full(par, z, out, |m, y, f| {
            let mu = if m.in_contact(y) {
                sign * mu_of(par, m.v_rel(y))?
            } else {
                0.0
            };
            m.rhs_mu(0.0, y, mu, f);
            Ok(par.kappa * (y[0].hypot(y[1]) - 1.0))
        }),
    }
}

/// The full model's field in the frame rotating at `Omega`
/// ([`crate::forward_whirl::rotating_frame`]), `inertial(model, y, f)` writing the
/// inertial field and returning the signed normal force.
fn rotating_full(
    par: &Params,
    z: &[f64],
    out: &mut [f64],
    inertial: impl FnOnce(&FullModel, &[f64; 6], &mut [f64; 6]) -> Result<f64, ContinuationError>,
) -> Result<f64, ContinuationError> {
    let m = FullModel::new(*par).map_err(|e| ContinuationError::Domain(e.to_string()))?;
    rotating_frame(par.omega, z, out, |y, f| inertial(&m, y, f))
}

/// [`field`] with the full model's contact force continued analytically past `rho = 1`:
/// `F_n = kappa (rho - 1)` and the friction force `mu F_n` whatever the sign of `rho - 1`
/// (`FullModel::friction_split` with `contact`); the rigid model's field is [`field`].
/// At an equilibrium in contact the two fields agree within `|rho - 1|` of it, so their
/// derivatives there are the same, and the continued one has them on the unit scale: the
/// difference steps of the first Lyapunov coefficient ([`hopf_coefficient`]) need not
/// shrink with the distance to lift-off.
pub fn field_in_contact(
    model: EqModel,
    par: &Params,
    sign: f64,
    z: &[f64],
    out: &mut [f64],
) -> Result<f64, ContinuationError> {
    match model {
        EqModel::Rigid => field(model, par, sign, z, out),
        EqModel::Full => rotating_full(par, z, out, |m, y, f| {
            let mu = sign * mu_of(par, m.v_rel(y))?;
            let (f0, d, f_n) = m.friction_split(0.0, y, y[0].hypot(y[1]), true);
            for i in 0..6 {
                f[i] = f0[i] + mu * f_n * d[i];
            }
            Ok(f_n)
        }),
    }
}

impl ContinuationProblem for Equilibria {
    fn dim(&self) -> usize {
        self.states()
    }

    /// The field, the full model's with the contact force continued past lift-off
    /// ([`field_in_contact`]): the same field wherever `rho > 1`, so the same equilibria in
    /// contact and the same derivatives there, and a branch reaching `F_n = 0` crosses it
    /// smoothly, where its `LO` is located (the real field's kink at `rho = 1`, Eq. 15, is
    /// the end of the branch, not a wall Newton runs into). Until 2026-12-25 the real field,
    /// with difference steps shrunk to a twentieth of `rho - 1` to stay off the kink: their
    /// rounding (`eps kappa / h`) grew without bound towards lift-off, and the full model's
    /// curves ended there with a failed step, not an `LO`.
    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        self.field_in_contact_at(p, u, out)?;
        if out.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(ContinuationError::Domain(format!(
                "non-finite field at p = {p}"
            )))
        }
    }
}

pub use super::problem::scaled_jacobian;

/// `prod_{i<j} (lambda_i + lambda_j)` (real: the eigenvalues come in conjugate pairs).
pub fn hopf_product(e: &Eigen) -> f64 {
    let n = e.re.len();
    let (mut re, mut im) = (1.0f64, 0.0f64);
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (e.re[i] + e.re[j], e.im[i] + e.im[j]);
            let r = re * a - im * b;
            im = re * b + im * a;
            re = r;
        }
    }
    re
}

/// The complex eigenvalue (positive imaginary part) nearest the imaginary axis, as
/// `(re, im)`; `None` if all are real.
pub fn critical_pair(e: &Eigen) -> Option<(f64, f64)> {
    critical_pair_in(e, None)
}

/// The frequencies `(lo, hi)` a Hopf curve's critical pair is taken from (`None`: any).
pub type Band = Option<(f64, f64)>;

/// The index in `e` of the critical eigenvalue (`Im > 0`): of those with `Im` in `band`,
/// the nearest the imaginary axis; without one in the band, of all complex ones.
///
/// A Hopf curve follows one pair; where another pair crosses the axis (a double Hopf
/// point, e.g. the full model's stator contact mode near `sqrt(kappa)` crossing the
/// torsional pair near 3.2) the pair nearest the axis alone would switch between the two,
/// and the curve's condition with it. A band around the start's frequency keeps the pair.
pub fn critical_index(e: &Eigen, band: Band) -> Option<usize> {
    let scale = e.re.iter().chain(&e.im).fold(1.0f64, |a, v| a.max(v.abs()));
    let pick = |in_band: &dyn Fn(f64) -> bool| {
        (0..e.re.len())
            .filter(|&i| e.im[i] > 1e-9 * scale && in_band(e.im[i]))
            .min_by(|&a, &b| e.re[a].abs().total_cmp(&e.re[b].abs()))
    };
    pick(&|w| band.is_none_or(|(lo, hi)| (lo..=hi).contains(&w))).or_else(|| pick(&|_| true))
}

/// [`critical_pair`] taken from `band` ([`critical_index`]).
pub fn critical_pair_in(e: &Eigen, band: Band) -> Option<(f64, f64)> {
    critical_index(e, band).map(|i| (e.re[i], e.im[i]))
}

/// Number of eigenvalues with positive real part.
pub fn n_unstable(e: &Eigen) -> usize {
    e.re.iter().filter(|r| **r > 0.0).count()
}

/// The test functions `LP`, `HB`, `LO` of equilibria.
pub struct EqTests;

impl TestFunctions<Equilibria> for EqTests {
    fn names(&self) -> Vec<String> {
        vec!["LP".into(), "HB".into(), "LO".into()]
    }

    fn eval(
        &self,
        prob: &Equilibria,
        u: &[f64],
        p: f64,
        t: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let n = prob.states();
        let eig = eigenvalues(&prob.jacobian_z(u, p)?, n);
        let (_, _, f_n) = prob.observe(u, p)?;
        Ok(vec![t[n], hopf_product(&eig), f_n])
    }

    fn terminal(&self, k: usize) -> bool {
        k == 2
    }

    /// A zero of the Hopf product is a Hopf point only if the pair summing to zero is
    /// complex (not a neutral saddle `+-a`).
    fn confirm(&self, k: usize, prob: &Equilibria, pt: &Point) -> bool {
        if k != 1 {
            return true;
        }
        prob.jacobian_z(&pt.u, pt.p)
            .map(|j| hopf_is_complex(&eigenvalues(&j, prob.states())))
            .unwrap_or(false)
    }
}

/// Whether the pair `(i, j)` minimising `|lambda_i + lambda_j|` is a complex pair.
pub fn hopf_is_complex(e: &Eigen) -> bool {
    let n = e.re.len();
    let mut best = (f64::INFINITY, false);
    for i in 0..n {
        for j in i + 1..n {
            let s = (e.re[i] + e.re[j]).hypot(e.im[i] + e.im[j]);
            if s < best.0 {
                best = (s, e.im[i].abs() > 1e-9 * (1.0 + e.re[i].abs()));
            }
        }
    }
    best.1
}

/// One point of an equilibrium branch, with its eigenvalues.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EqPoint {
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// `LP`, `HB`, `LO`, `EP`, or empty.
    pub label: String,
    /// The state `z`.
    pub z: Vec<f64>,
    /// Whirl phase `gamma_o` (`gamma - Omega tau`), wrapped to `(-pi, pi]`.
    pub gamma_o: f64,
    /// Twist `theta_o`.
    pub theta_o: f64,
    /// Normal force.
    pub f_n: f64,
    /// Eigenvalues of `F_z`.
    pub eig: Eigen,
    /// Eigenvalues with positive real part.
    pub n_unstable: usize,
    /// Largest real part.
    pub max_re: f64,
}

impl EqPoint {
    /// All eigenvalues in the open left half plane.
    pub fn stable(&self) -> bool {
        self.n_unstable == 0 && self.max_re < 0.0
    }
}

/// A special point of an equilibrium branch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EqSpecial {
    /// `LP`, `HB`, `LO` or `EP`.
    pub label: String,
    /// Drive speed.
    pub omega: f64,
    /// Zero-speed friction coefficient.
    pub mu_o: f64,
    /// Index in [`EqBranch::points`].
    pub index: usize,
    /// Frequency and first Lyapunov coefficient at `HB`.
    pub hopf: Option<HopfCoefficient>,
    /// `supercritical`/`subcritical` at `HB`, or `unresolved` where the sign of `l1` is not
    /// ([`l1_resolved`]).
    pub criticality: Option<String>,
    /// Why the branch ended, at `EP`.
    pub reason: Option<String>,
    /// Whether the zero was located to `locate_tol` (false: the point after it, unlocated).
    pub located: bool,
}

/// An equilibrium branch with eigenvalues and special points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EqBranch {
    /// The model.
    pub model: EqModel,
    /// The continued parameter.
    pub param: EqParam,
    /// The points in order (special points included, labelled).
    pub points: Vec<EqPoint>,
    /// The special points (the last is the `EP`).
    pub specials: Vec<EqSpecial>,
    /// Why the branch ended.
    pub end: EndReason,
    /// The continuation settings.
    pub settings: Settings,
}

/// The first Lyapunov coefficient of the equilibrium `z` at parameter `p`, with the
/// frequency of its critical pair.
pub fn hopf_coefficient(prob: &Equilibria, z: &[f64], p: f64) -> Option<HopfCoefficient> {
    hopf_coefficient_in(prob, z, p, None)
}

/// [`hopf_coefficient`] of the critical pair taken from `band` ([`critical_index`]).
pub fn hopf_coefficient_in(
    prob: &Equilibria,
    z: &[f64],
    p: f64,
    band: Band,
) -> Option<HopfCoefficient> {
    let jac = prob.jacobian_z(z, p).ok()?;
    let (_, w) = critical_pair_in(&eigenvalues(&jac, prob.states()), band)?;
    hopf_coefficient_at(prob, z, p, &jac, w, 1.0)
}

/// Whether `l1`, the coefficient at `(z, p)` of the pair of frequency `w`, is resolved: it
/// and its value with difference steps twice as long differ by less than a tenth of it
/// (otherwise rounding or truncation is as large as `l1` itself: the stator's contact mode
/// has `l1` of order 1e-6 to 1e-5, which changed by up to 10x between the plain step
/// sizes, before the full model's `l1` was extrapolated from longer ones,
/// [`hopf_coefficient_at`]).
pub fn l1_resolved(prob: &Equilibria, z: &[f64], p: f64, w: f64, l1: f64) -> bool {
    let twice = prob
        .jacobian_z(z, p)
        .ok()
        .and_then(|jac| hopf_coefficient_at(prob, z, p, &jac, w, 2.0));
    twice.is_some_and(|h| (l1 - h.l1).abs() < 0.1 * l1.abs())
}

/// The first Lyapunov coefficient at `(z, p)` with Jacobian `jac`, of the pair of
/// frequency `w`, with the difference steps times `scale`.
///
/// The full model: Richardson's extrapolation from the steps times `2 scale` and `4
/// scale`, `(4 l1(2h) - l1(4h)) / 3`. Its contact force is `kappa`-sized, and so are the
/// difference errors of the second and third derivatives, truncation `O(kappa h^2)` and
/// rounding `O(eps kappa / h^3)`: at `kappa = 4e4` both near `1e-6` at the plain steps
/// (measured: `l1` at a `GH` of the Hopf curve from steps times 0.25 to 8 reads 1.3e-6,
/// 1.1e-6, 9e-8, -3.3e-6, -1.6e-5, -6.9e-5, the truncation growing like `h^2` from
/// there), which moved the `GH` points by up to `1e-3` along the curve, as far as `kappa`
/// from 10^4 to 4e4 moves them. The extrapolation removes the `h^2` term, and the longer
/// steps cut the rounding by 8 to 64 (the same `GH` point: 1.13e-6 from steps times 2
/// and 4, 1.14e-6 from 4 and 8).
pub fn hopf_coefficient_at(
    prob: &Equilibria,
    z: &[f64],
    p: f64,
    jac: &[f64],
    w: f64,
    scale: f64,
) -> Option<HopfCoefficient> {
    // The equilibria's residual, the field with the contact force continued past lift-off:
    // the same derivatives at an equilibrium in contact, smooth on the unit scale, so the
    // difference steps are eps^(1/4) and eps^(1/5) whatever rho - 1 (steps limited to a
    // fifth of rho - 1, as until 2026-12-25, made the third differences' rounding
    // eps |f| / h^3 reach l1's size near lift-off: dozens of spurious GH on the full
    // model's Hopf curve).
    let f = |x: &[f64], out: &mut [f64]| {
        if prob.residual(x, p, out).is_err() {
            out.fill(f64::NAN);
        }
    };
    match prob.model {
        EqModel::Rigid => first_lyapunov(&f, z, jac, w, scale),
        EqModel::Full => {
            let near = first_lyapunov(&f, z, jac, w, 2.0 * scale)?;
            let far = first_lyapunov(&f, z, jac, w, 4.0 * scale)?;
            Some(HopfCoefficient {
                l1: (4.0 * near.l1 - far.l1) / 3.0,
                ..near
            })
        }
    }
}

fn end_reason_text(e: &EndReason) -> String {
    match e {
        EndReason::ParameterBound { bound } => format!("parameter bound {bound}"),
        EndReason::Terminal { label } => format!("{label}: the contact branch ends"),
        EndReason::Closed => "the branch closed".into(),
        EndReason::MaxPoints => "point budget spent".into(),
        EndReason::StepFailed { ds, reason } => format!("step failed at ds = {ds:e}: {reason}"),
    }
}

/// Turn an engine branch into an equilibrium branch: eigenvalues at every point, labels,
/// `HB` coefficients, and a final `EP`.
pub fn annotate(prob: &Equilibria, b: &Branch) -> Result<EqBranch, ContinuationError> {
    let mut points = Vec::with_capacity(b.points.len());
    for q in &b.points {
        let eig = eigenvalues(&prob.jacobian_z(&q.u, q.p)?, prob.states());
        let (gamma_o, theta_o, f_n) = prob.observe(&q.u, q.p)?;
        let (omega, mu_o) = prob.omega_mu(q.p);
        points.push(EqPoint {
            omega,
            mu_o,
            label: String::new(),
            z: q.u.clone(),
            gamma_o,
            theta_o,
            f_n,
            n_unstable: n_unstable(&eig),
            max_re: eig.max_re(),
            eig,
        });
    }
    let mut specials = Vec::new();
    for s in &b.specials {
        // The engine pushes each special point right after `after`.
        let index = s.after + 1;
        let (omega, mu_o) = prob.omega_mu(s.point.p);
        let hopf = (s.label == "HB")
            .then(|| hopf_coefficient(prob, &s.point.u, s.point.p))
            .flatten();
        points[index].label = s.label.clone();
        specials.push(EqSpecial {
            label: s.label.clone(),
            omega,
            mu_o,
            index,
            criticality: hopf.map(|h| {
                let resolved = l1_resolved(prob, &s.point.u, s.point.p, h.frequency, h.l1);
                if resolved {
                    h.criticality()
                } else {
                    "unresolved"
                }
                .to_string()
            }),
            hopf,
            reason: (s.label == "EP").then(|| end_reason_text(&b.end)),
            located: s.located,
        });
    }
    let last = points.len() - 1;
    if !matches!(b.end, EndReason::ParameterBound { .. }) {
        let (omega, mu_o) = (points[last].omega, points[last].mu_o);
        if points[last].label.is_empty() {
            points[last].label = "EP".into();
        }
        specials.push(EqSpecial {
            label: "EP".into(),
            omega,
            mu_o,
            index: last,
            hopf: None,
            criticality: None,
            reason: Some(end_reason_text(&b.end)),
            located: true,
        });
    }
    if specials.first().is_none_or(|s| s.index != 0) {
        points[0].label = "EP".into();
        let (omega, mu_o) = (points[0].omega, points[0].mu_o);
        specials.insert(
            0,
            EqSpecial {
                label: "EP".into(),
                omega,
                mu_o,
                index: 0,
                hopf: None,
                criticality: None,
                reason: Some("start".into()),
                located: true,
            },
        );
    }
    Ok(EqBranch {
        model: prob.model,
        param: prob.param,
        points,
        specials,
        end: b.end.clone(),
        settings: b.settings,
    })
}

/// Continue the forward whirl of `model` in `param` from `from` towards `to` (the other of
/// `(Omega, mu_o)` taken from `params`), starting at the closed-form primary root.
pub fn equilibrium_branch(
    params: Params,
    model: EqModel,
    param: EqParam,
    from: f64,
    to: f64,
    settings: &Settings,
) -> Result<EqBranch, ContinuationError> {
    let prob = Equilibria::new(params, model, param);
    let u = prob.closed_form_start(from)?;
    let set = Settings {
        p_min: from.min(to),
        p_max: from.max(to),
        direction: if to >= from { 1.0 } else { -1.0 },
        ..*settings
    };
    let b = continue_branch(
        &prob,
        &EqTests,
        &Start {
            u,
            p: from,
            tangent: None,
        },
        &set,
    )?;
    annotate(&prob, &b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_critical_pair_stays_in_its_band_where_another_is_nearer_the_axis() {
        // A contact pair at 50 nearer the axis than the torsional pair at 3.3.
        let e = Eigen {
            re: vec![1e-12, 1e-12, 2e-9, 2e-9, -0.2, -0.2],
            im: vec![50.0, -50.0, 3.3, -3.3, 2.6, -2.6],
        };
        assert_eq!(critical_pair(&e), Some((1e-12, 50.0)));
        assert_eq!(critical_pair_in(&e, Some((1.6, 6.4))), Some((2e-9, 3.3)));
        assert_eq!(
            critical_pair_in(&e, Some((25.0, 100.0))),
            Some((1e-12, 50.0))
        );
        // No pair in the band: the nearest the axis.
        assert_eq!(
            critical_pair_in(&e, Some((200.0, 400.0))),
            Some((1e-12, 50.0))
        );
    }

    #[test]
    fn the_contact_continued_field_is_the_field_in_contact_and_smooth_across_lift_off() {
        let p = Params {
            zeta_t: 0.01,
            ..Params::default()
        }
        .with_mu_o(0.3);
        let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
        // In contact (rho = 1.002): the same numbers as the model's field.
        let z = [1.001, 0.0632, 0.01, 0.02, -0.03, 0.1];
        let fa = field(EqModel::Full, &p, 1.0, &z, &mut a).unwrap();
        let fb = field_in_contact(EqModel::Full, &p, 1.0, &z, &mut b).unwrap();
        assert!(fa > 0.0 && (fa - fb).abs() < 1e-9 * fa);
        for i in 0..6 {
            assert!(
                (a[i] - b[i]).abs() < 1e-9 * (1.0 + a[i].abs()),
                "{i}: {a:?} {b:?}"
            );
        }
        // Across rho = 1 the continued field is smooth: its second difference along x
        // is that of a smooth function (O(h^2)), where the model's has the kink's O(kappa h).
        let second = |f: &dyn Fn(&[f64], &mut [f64]) -> f64, x0: f64, h: f64| {
            let at = |x: f64| {
                let mut out = [0.0; 6];
                f(&[x, 0.0, 0.01, 0.02, -0.03, 0.1], &mut out);
                out[3]
            };
            (at(x0 + h) - 2.0 * at(x0) + at(x0 - h)) / (h * h)
        };
        let model = |z: &[f64], out: &mut [f64]| field(EqModel::Full, &p, 1.0, z, out).unwrap();
        let continued =
            |z: &[f64], out: &mut [f64]| field_in_contact(EqModel::Full, &p, 1.0, z, out).unwrap();
        let (c1, c2) = (second(&continued, 1.0, 1e-3), second(&continued, 1.0, 5e-4));
        assert!((c1 - c2).abs() < 1e-3 * (1.0 + c1.abs()), "{c1} {c2}");
        // The kink of kappa (rho - 1)_+ gives kappa / h: 1e7 here.
        let k = second(&model, 1.0, 1e-3);
        assert!(k.abs() > 0.5 * p.kappa / 1e-3, "the model's kink: {k}");
        assert!(c1.abs() < 1e-3 * k.abs());
    }
}
