//! Two-parameter curves of cycle bifurcations of the rigid model in `(Omega, mu_o)`
//! (issue 12): grazing (`GR`) and period doubling (`PD`) of the Hopf-born cycles.
//!
//! Unknowns `u = [z0 (4), T, mu_o]`, parameter `p = Omega`, equations: the single-shooting
//! residual and phase condition of [`crate::continuation::periodic::Shooting`] on
//! [`RigidCycles`] at `mu_o = u[5]`, and one scalar condition `g`:
//!
//! - **grazing** ([`CycleCurveKind::Grazing`]): `g = min_t F_n(z(t))`, the smallest normal
//!   force over the orbit. The minimum is taken at an interior time `t*` with
//!   `dF_n/dt(t*) = 0` (`d^2F_n/dt^2 > 0`), which the orbit integration locates as an event
//!   (`f_n-min`, a root of `dF_n/dt`) to the ODE tolerance. By the implicit function theorem
//!   `t*` is a smooth function of `(z0, T, Omega, mu_o)` and so is `g`; its derivative is
//!   that of `F_n(phi_{t*}(z0))` at fixed `t*` (envelope theorem: `dg/dt* = 0`), so an error
//!   `e` in `t*` enters `g` only as `e^2`. That is the system with `t*` as an extra unknown
//!   and `dF_n/dt(t*) = 0` as an extra equation, with `t*` eliminated by the event location.
//!   The row of `g` from the monodromy's own integration ([`CycleCurveProblem::grazing_jacobian`]),
//!   else by central differences (steps `1e-5 max(|x|, 1)`: truncation `1e-10`, rounding
//!   `1e-11 / 1e-5 = 1e-6` relative, ample for Newton, which converges to the residual, not
//!   to the Jacobian's accuracy). Smooth as long as the minimum stays unique and interior
//!   (two equal minima would make a kink).
//! - **period doubling** ([`CycleCurveKind::PeriodDoubling`]): `g = det(M + I)` with `M` the
//!   monodromy (saltation included): `2 prod (1 + mu_i)` over the non-trivial multipliers,
//!   smooth, zero when a real multiplier passes -1; **Neimark-Sacker**
//!   ([`CycleCurveKind::NeimarkSacker`]): `g = det(C2(M) - I)` ([`ns_condition`]); **fold
//!   of cycles** ([`CycleCurveKind::Fold`]): `g` the sum of the principal 3-minors of
//!   `M - I`, which is `prod (mu_i - 1)` over the non-trivial multipliers (the trivial one
//!   being 1), zero when a multiplier passes +1 (`LPC`). Their row of the Jacobian by the
//!   chain rule through `M` ([`CycleCurveProblem::multiplier_jacobian`]).
//!
//! Along the `PD`, `NS` and `LPC` curves the codim-2 points (fold-flip, the strong
//! resonances, fold-NS, flip-NS) are located and labelled ([`codim2_names`],
//! [`super::degeneracies`]); they do not end the curve.
//!
//! A curve starts from the special point of the one-parameter cycle branch (in `Omega`, at
//! the start's `mu_o`, born at the whirl's Hopf point nearest the start's `Omega` inside
//! the box) nearest the start, and is continued both ways until it closes, reaches a `mu_o`
//! edge of the box (`EP`), an `Omega` edge, a grazing curve reaches the whirl's lift-off
//! line (`LO`), or a step fails. Where a step fails at a kink of the shooting map (the
//! critical orbit's segment sequence changes), the curve is restarted past it
//! (`continue_half`), as a cycle branch is; where a short segment of the orbit shrinks
//! towards such a change (`segment_margin`), the piece ends ahead of it and the half
//! jumps it (`jump_segment_change`) instead of creeping up to it.

use super::degeneracies;
use super::{end_text, ParamBox};
use crate::continuation::arclength::{continue_branch, null_tangent, EndReason, Settings, Start};
use crate::continuation::arclength::{Point, TestFunctions};
use crate::continuation::periodic::branch::{continue_cycles, start_at_hopf, start_at_pd};
use crate::continuation::periodic::dual::Dual;
use crate::continuation::periodic::floquet::floquet;
use crate::continuation::periodic::hopf::nearest_hopf;
use crate::continuation::periodic::orbit::OrbitEnd;
use crate::continuation::periodic::shooting::newton_fixed_p;
use crate::continuation::periodic::{CycleParam, OrbitOptions, RigidCycles, Shooting};
use crate::continuation::problem::SwapLast;
use crate::continuation::{ContinuationError, ContinuationProblem};
use crate::params::Params;
use nalgebra::Matrix4;
use serde::Serialize;

/// Which cycle bifurcation a curve follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CycleCurveKind {
    /// Grazing (`GR`): the orbit's smallest `F_n` is zero.
    Grazing,
    /// Period doubling (`PD`): a multiplier at -1.
    PeriodDoubling,
    /// Neimark-Sacker (`NS`): a complex pair of multipliers on the unit circle.
    NeimarkSacker,
    /// Fold of cycles (`LPC`): a non-trivial multiplier at +1.
    Fold,
}

impl CycleCurveKind {
    /// The label of the point followed (as on a cycle branch).
    pub fn label(&self) -> &'static str {
        match self {
            CycleCurveKind::Grazing => "GR",
            CycleCurveKind::PeriodDoubling => "PD",
            CycleCurveKind::NeimarkSacker => "NS",
            CycleCurveKind::Fold => "LPC",
        }
    }
}

/// The defining system of a curve of cycle bifurcations (module doc).
#[derive(Debug)]
pub struct CycleCurveProblem {
    /// The parameters (`Omega` and `mu_o` replaced by `p` and `u[5]`).
    pub base: Params,
    /// The kind.
    pub kind: CycleCurveKind,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
    /// The last Jacobian `(x = (u, p), dF/du, dF/dp)`, reused at a point within
    /// `1e-9 (1 + |x|)` (max-norms) of its `x`: the engine's tangent at a converged point,
    /// whose last Newton step from the point of the last Jacobian was below the step
    /// tolerance `1e-9 (1 + |x|)`. The Jacobian moves by about that relative amount, far
    /// below its own difference error (about `2e-6`).
    cache: std::sync::Mutex<Option<JacobianCache>>,
    /// The last variational orbit `(x = (u, p), orbit)` of a `PD` / `NS` residual, reused by
    /// the Jacobian at the same `x` (the engine's Newton asks for the residual, then the
    /// Jacobian, at each iterate).
    orbit: std::sync::Mutex<Option<(Vec<f64>, OrbitEnd)>>,
}

/// A Jacobian kept by [`CycleCurveProblem`].
type JacobianCache = (Vec<f64>, Vec<f64>, Vec<f64>);

impl Clone for CycleCurveProblem {
    fn clone(&self) -> Self {
        CycleCurveProblem {
            base: self.base,
            kind: self.kind,
            opts: self.opts.clone(),
            cache: std::sync::Mutex::new(None),
            orbit: std::sync::Mutex::new(None),
        }
    }
}

impl CycleCurveProblem {
    /// The problem for `base`, default orbit settings.
    pub fn new(base: Params, kind: CycleCurveKind) -> Self {
        CycleCurveProblem {
            base,
            kind,
            opts: OrbitOptions::default(),
            cache: std::sync::Mutex::new(None),
            orbit: std::sync::Mutex::new(None),
        }
    }

    /// The one-parameter cycles in `Omega` at `mu_o`.
    pub fn at_mu(&self, mu_o: f64) -> Result<RigidCycles, ContinuationError> {
        Ok(RigidCycles {
            base: CycleParam::at_mu_o(&self.base, mu_o)?,
            param: CycleParam::Omega,
            opts: self.opts.clone(),
        })
    }

    /// The scalar condition `g` at `u = (z0, T, mu_o)`, `Omega = p`.
    pub fn condition(&self, u: &[f64], p: f64) -> Result<f64, ContinuationError> {
        let o = self
            .at_mu(u[5])?
            .orbit(p, &u[..4], u[4], self.kind != CycleCurveKind::Grazing)?;
        self.condition_of(&o)
    }

    /// The condition `g` of one orbit (variational for `PD` / `NS`).
    fn condition_of(&self, o: &OrbitEnd) -> Result<f64, ContinuationError> {
        if self.kind == CycleCurveKind::Grazing {
            return Ok(o.extrema.f_n_min);
        }
        let m = Matrix4::from_row_slice(&o.phi.ok_or(ContinuationError::Singular)?);
        Ok(multiplier_condition(self.kind, &m))
    }

    /// The orbit over one period from `u` at `Omega = p` with its monodromy, the last
    /// residual's if that was at the same point.
    fn variational_orbit(&self, u: &[f64], p: f64) -> Result<OrbitEnd, ContinuationError> {
        let mut x = u.to_vec();
        x.push(p);
        if let Ok(c) = self.orbit.lock() {
            if let Some((xc, o)) = c.as_ref() {
                if *xc == x {
                    return Ok(o.clone());
                }
            }
        }
        let o = self.at_mu(u[5])?.orbit(p, &u[..4], u[4], true)?;
        if let Ok(mut c) = self.orbit.lock() {
            *c = Some((x, o.clone()));
        }
        Ok(o)
    }
}

/// The condition of a `PD` (`det(M + I)`) or `NS` ([`ns_condition`]) curve at the
/// monodromy `m`.
pub fn multiplier_condition(kind: CycleCurveKind, m: &Matrix4<f64>) -> f64 {
    match kind {
        CycleCurveKind::PeriodDoubling => (m + Matrix4::identity()).determinant(),
        CycleCurveKind::Fold => {
            let a = m - Matrix4::identity();
            (0..4).map(|k| principal_minor(&a, k).determinant()).sum()
        }
        _ => ns_condition(m),
    }
}

/// The principal 3 x 3 minor of `a` without row and column `k`.
fn principal_minor(a: &Matrix4<f64>, k: usize) -> nalgebra::Matrix3<f64> {
    let idx: Vec<usize> = (0..4).filter(|&i| i != k).collect();
    nalgebra::Matrix3::from_fn(|r, c| a[(idx[r], idx[c])])
}

/// The derivative of [`multiplier_condition`] at `m` in the direction `dm`, by Jacobi's
/// formula: `d det(A) = sum_i det(A with its row i replaced by row i of dA)` (exact: `det`
/// is linear in each row), with `dA = dM` for `PD`, `dA = dC2(M)[dM]` for `NS` (the
/// minors' product rule), and for `LPC` the sum over the principal 3-minors of `M - I`
/// with their minors of `dM`.
pub fn multiplier_condition_derivative(
    kind: CycleCurveKind,
    m: &Matrix4<f64>,
    dm: &Matrix4<f64>,
) -> f64 {
    match kind {
        CycleCurveKind::PeriodDoubling => det_derivative(&(m + Matrix4::identity()), dm),
        CycleCurveKind::Fold => {
            let a = m - Matrix4::identity();
            (0..4)
                .map(|k| det_derivative(&principal_minor(&a, k), &principal_minor(dm, k)))
                .sum()
        }
        _ => {
            let c = second_compound(m) - nalgebra::Matrix6::identity();
            det_derivative(&c, &second_compound_derivative(m, dm))
        }
    }
}

/// `d det(A)[dA]`, Jacobi's formula row by row.
fn det_derivative<const N: usize>(
    a: &nalgebra::SMatrix<f64, N, N>,
    da: &nalgebra::SMatrix<f64, N, N>,
) -> f64 {
    (0..N)
        .map(|i| {
            let mut b = nalgebra::DMatrix::from_fn(N, N, |r, c| a[(r, c)]);
            for c in 0..N {
                b[(i, c)] = da[(i, c)];
            }
            b.determinant()
        })
        .sum()
}

/// The index pairs `i < j` of the second compound's rows and columns.
const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// The second compound `C2(M)`: the `6 x 6` matrix of the `2 x 2` minors of `M`.
pub fn second_compound(m: &Matrix4<f64>) -> nalgebra::Matrix6<f64> {
    let mut c = nalgebra::Matrix6::zeros();
    for (a, &(p, q)) in PAIRS.iter().enumerate() {
        for (b, &(r, s)) in PAIRS.iter().enumerate() {
            c[(a, b)] = m[(p, r)] * m[(q, s)] - m[(p, s)] * m[(q, r)];
        }
    }
    c
}

/// The derivative of [`second_compound`] at `m` in the direction `dm`.
fn second_compound_derivative(m: &Matrix4<f64>, dm: &Matrix4<f64>) -> nalgebra::Matrix6<f64> {
    let mut c = nalgebra::Matrix6::zeros();
    for (a, &(p, q)) in PAIRS.iter().enumerate() {
        for (b, &(r, s)) in PAIRS.iter().enumerate() {
            c[(a, b)] = dm[(p, r)] * m[(q, s)] + m[(p, r)] * dm[(q, s)]
                - dm[(p, s)] * m[(q, r)]
                - m[(p, s)] * dm[(q, r)];
        }
    }
    c
}

/// `det(C2(M) - I)`, with `C2(M)` the second compound of `M` (the `6 x 6` matrix of its
/// `2 x 2` minors, eigenvalues `mu_i mu_j`, `i < j`): `prod_{i<j} (mu_i mu_j - 1)`, a
/// polynomial in the entries of `M`, zero when a complex pair is on the unit circle (and at
/// a neutral saddle, real `mu_i mu_j = 1`).
pub fn ns_condition(m: &Matrix4<f64>) -> f64 {
    (second_compound(m) - nalgebra::Matrix6::identity()).determinant()
}

impl ContinuationProblem for CycleCurveProblem {
    fn dim(&self) -> usize {
        6
    }

    /// The shooting residual and `g` from one orbit (variational for `PD` / `NS`, kept for
    /// the Jacobian at the same point).
    /// `PD` / `NS`: a Jacobian costs six variational orbits, a residual one, so the
    /// corrector runs Broyden's iterations from the Jacobian of the point a step starts from
    /// (the engine computes it there for the tangent), corrected again at the same step
    /// where Broyden fails ([`Self::quasi_newton_falls_back`]). Both stop at the same
    /// tolerances (residual and last step below `1e-9`), so the points are on the curve to
    /// Newton's tolerance (test: `broyden_curve_points_are_newton_points`). The grazing
    /// curve keeps Newton (its Jacobian is one variational orbit and four plain ones).
    fn prefers_quasi_newton(&self) -> bool {
        self.kind != CycleCurveKind::Grazing
    }

    /// Where Broyden fails on a `PD` / `NS` curve (on the `NS` loop 39 times in 132 steps
    /// when each failure halves the step), Broyden again from the Jacobian at the
    /// predictor, then Newton, at the same step size: halving instead doubles the points
    /// of the loop (132 against 68 with Newton alone) and costs more orbits than it saves.
    fn quasi_newton_falls_back(&self) -> bool {
        self.kind != CycleCurveKind::Grazing
    }

    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        check_period(u[4])?;
        let o = if self.kind == CycleCurveKind::Grazing {
            self.at_mu(u[5])?.orbit(p, &u[..4], u[4], false)?
        } else {
            self.variational_orbit(u, p)?
        };
        for i in 0..4 {
            out[i] = o.z[i] - u[i];
        }
        // The phase condition gamma'(0) = Omega (RigidCycles::phase).
        out[4] = u[2] - p;
        out[5] = self.condition_of(&o)?;
        Ok(())
    }

    /// Rows of the shooting residual: analytic in `(z0, T)`, central differences in `p`
    /// (from [`Shooting`]) and in `mu_o` (step `eps^(1/3) max(|mu_o|, 1)`); the row of `g`
    /// by central differences in everything (module doc), except on a grazing curve with
    /// an interior minimum of `F_n` ([`Self::grazing_jacobian`]).
    fn jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let mut x = u.to_vec();
        x.push(p);
        let scale = 1.0 + x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if let Ok(c) = self.cache.lock() {
            if let Some((xc, jc, pc)) = c.as_ref() {
                let d = xc
                    .iter()
                    .zip(&x)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                if xc.len() == x.len() && d <= 1e-9 * scale {
                    ju.copy_from_slice(jc);
                    jp.copy_from_slice(pc);
                    return Ok(());
                }
            }
        }
        if self.kind == CycleCurveKind::Grazing {
            self.grazing_jacobian(u, p, ju, jp)?;
        } else {
            self.multiplier_jacobian(u, p, ju, jp)?;
        }
        if let Ok(mut c) = self.cache.lock() {
            *c = Some((x, ju.to_vec(), jp.to_vec()));
        }
        Ok(())
    }
}

impl CycleCurveProblem {
    /// The Jacobian with the row of `g` by central differences in every unknown (steps
    /// `1e-5 max(|x|, 1)`), 14 orbit integrations for that row alone.
    pub fn difference_jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let shoot = Shooting(self.at_mu(u[5])?);
        let (mut j5, mut jp5) = ([0.0; 25], [0.0; 5]);
        shoot.jacobian(&u[..5], p, &mut j5, &mut jp5)?;
        for i in 0..5 {
            ju[i * 6..i * 6 + 5].copy_from_slice(&j5[i * 5..i * 5 + 5]);
            jp[i] = jp5[i];
        }
        let h = f64::EPSILON.cbrt() * u[5].abs().max(1.0);
        let (mut a, mut b) = ([0.0; 5], [0.0; 5]);
        Shooting(self.at_mu(u[5] + h)?).residual(&u[..5], p, &mut a)?;
        Shooting(self.at_mu(u[5] - h)?).residual(&u[..5], p, &mut b)?;
        for i in 0..5 {
            ju[i * 6 + 5] = (a[i] - b[i]) / (2.0 * h);
        }
        let mut x = u.to_vec();
        x.push(p);
        for k in 0..7 {
            let h = 1e-5 * x[k].abs().max(1.0);
            let mut xp = x.clone();
            xp[k] += h;
            let gp = self.condition(&xp[..6], xp[6])?;
            xp[k] -= 2.0 * h;
            let gm = self.condition(&xp[..6], xp[6])?;
            let d = (gp - gm) / (2.0 * h);
            if k < 6 {
                ju[30 + k] = d;
            } else {
                jp[5] = d;
            }
        }
        Ok(())
    }

    /// The grazing curve's Jacobian from one variational orbit and four plain ones:
    /// the shooting rows in `(z0, T)` from the monodromy and the end field; the row of
    /// `g = F_n(z(t*))` in `z0` as `grad F_n(z*) Phi(t*)` (the state transition matrix at
    /// the interior minimum, saltations before it included; exact field derivatives by
    /// dual numbers) and 0 in `T` (an interior minimum does not move with the end time:
    /// envelope theorem, module doc); the columns in `Omega` and `mu_o` by central
    /// differences (steps `eps^(1/3) max(|x|, 1)`), each orbit giving both the shooting
    /// residual and `g`. Where the minimum is not interior (at a switch or an end of the
    /// orbit), [`Self::difference_jacobian`].
    pub fn grazing_jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let t = check_period(u[4])?;
        let sys = self.at_mu(u[5])?;
        let end = sys.orbit(p, &u[..4], t, true)?;
        let (Some(phi), Some(at)) = (end.phi, end.f_n_min_at) else {
            return self.difference_jacobian(u, p, ju, jp);
        };
        let Some(phi_at) = at.phi else {
            return self.difference_jacobian(u, p, ju, jp);
        };
        for i in 0..4 {
            for j in 0..4 {
                ju[i * 6 + j] = phi[i * 4 + j] - if i == j { 1.0 } else { 0.0 };
            }
            ju[i * 6 + 4] = end.f[i];
        }
        // The phase row gamma'(0) - Omega.
        ju[24..30].copy_from_slice(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        jp[4] = -1.0;
        let field = sys.field(p)?;
        let zd = [0, 1, 2, 3].map(|i| Dual::<4>::var(at.z[i], i));
        let grad = field.eval(at.mode, &zd).f_n.d;
        for j in 0..4 {
            ju[30 + j] = (0..4).map(|k| grad[k] * phi_at[k * 4 + j]).sum();
        }
        ju[34] = 0.0;
        // Omega and mu_o: one plain orbit each side gives residual and g together.
        let side = |mu: f64, w: f64| -> Result<([f64; 4], f64), ContinuationError> {
            let o = self.at_mu(mu)?.orbit(w, &u[..4], t, false)?;
            Ok((o.z, o.extrema.f_n_min))
        };
        let h = f64::EPSILON.cbrt() * p.abs().max(1.0);
        let (a, b) = (side(u[5], p + h)?, side(u[5], p - h)?);
        for i in 0..4 {
            jp[i] = (a.0[i] - b.0[i]) / (2.0 * h);
        }
        jp[5] = (a.1 - b.1) / (2.0 * h);
        let h = f64::EPSILON.cbrt() * u[5].abs().max(1.0);
        let (a, b) = (side(u[5] + h, p)?, side(u[5] - h, p)?);
        for i in 0..4 {
            ju[i * 6 + 5] = (a.0[i] - b.0[i]) / (2.0 * h);
        }
        ju[29] = 0.0;
        ju[35] = (a.1 - b.1) / (2.0 * h);
        Ok(())
    }

    /// The `PD` / `NS` curve's Jacobian from six variational orbits (the residual's own
    /// and five more), in place of one variational, four plain and fourteen variational ones
    /// with the row of `g` by central differences ([`Self::difference_jacobian`]):
    ///
    /// - the shooting rows in `(z0, T)` from the monodromy `M` and the end field, as
    ///   [`Self::grazing_jacobian`];
    /// - the row of `g(M)` by the chain rule, `dg/dx_k = g'(M)[dM/dx_k]`, `g'` exact
    ///   ([`multiplier_condition_derivative`]);
    /// - `dM/dT = J(z(T)) M` exactly (the variational equation at the end, `J` the end
    ///   mode's field Jacobian by dual numbers): no orbit;
    /// - `dM` along the flow at the start exactly, `J(z(T)) M - M J(z0)` (the start moved
    ///   along the orbit: `M(phi_s(z0)) = Phi_s(z(T)) M Phi_s(z0)^-1`), which gives the
    ///   `gamma'` column from the other three where `|gamma''(0)|` is at least a tenth of
    ///   the field's largest component (else that column by a difference too);
    /// - `dM/dx_k` for the other three of `z0`, `mu_o` and `Omega` by forward differences of the
    ///   monodromy, steps `1e-5 max(|x_k|, 1)` (truncation about `1e-5`, the orbit's
    ///   error `1e-11 / 1e-5 = 1e-6`: ample for Newton, which converges to the residual,
    ///   not to the Jacobian's accuracy); the `mu_o` and `Omega` orbits give the shooting
    ///   rows' columns too.
    ///
    /// Test: `multiplier_jacobians_equal_central_differences` (tests/cycle_curves.rs).
    pub fn multiplier_jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let t = check_period(u[4])?;
        let base = self.variational_orbit(u, p)?;
        let m = Matrix4::from_row_slice(&base.phi.ok_or(ContinuationError::Singular)?);
        for i in 0..4 {
            for j in 0..4 {
                ju[i * 6 + j] = m[(i, j)] - if i == j { 1.0 } else { 0.0 };
            }
            ju[i * 6 + 4] = base.f[i];
        }
        ju[24..30].copy_from_slice(&[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        jp[4] = -1.0;
        let (mut f, mut jac) = ([0.0; 4], [0.0; 16]);
        self.at_mu(u[5])?
            .field(p)?
            .jacobian(base.mode_end, &base.z, &mut f, &mut jac);
        let j_end = Matrix4::from_row_slice(&jac);
        let dm_dt = j_end * m;
        ju[34] = multiplier_condition_derivative(self.kind, &m, &dm_dt);
        // Along the flow at the start, exactly: M(phi_s(z0)) = Phi_s(z(T)) M Phi_s(z0)^-1,
        // so dM/ds = J(z(T)) M - M J(z0); with it, the gamma' column from the other three
        // (if gamma''(0) is not small: the orbit crosses its section transversally).
        let (mut f0, mut jac0) = ([0.0; 4], [0.0; 16]);
        self.at_mu(u[5])?
            .field(p)?
            .jacobian(base.mode_start, &u[..4], &mut f0, &mut jac0);
        let dm_flow = dm_dt - m * Matrix4::from_row_slice(&jac0);
        let f_norm = f0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let use_flow = f0[2].abs() >= 0.1 * f_norm;
        let mut x = u.to_vec();
        x.push(p);
        let mut dm_z = [Matrix4::zeros(); 4];
        for k in [0, 1, 2, 3, 5, 6] {
            if k == 2 && use_flow {
                continue;
            }
            let h = 1e-5 * x[k].abs().max(1.0);
            let mut xk = x.clone();
            xk[k] += h;
            let o = self.at_mu(xk[5])?.orbit(xk[6], &xk[..4], t, true)?;
            let mk = Matrix4::from_row_slice(&o.phi.ok_or(ContinuationError::Singular)?);
            let dm = (mk - m) / h;
            let dz: Vec<f64> = (0..4).map(|i| (o.z[i] - base.z[i]) / h).collect();
            match k {
                5 => {
                    for i in 0..4 {
                        ju[i * 6 + 5] = dz[i];
                    }
                    ju[29] = 0.0;
                    ju[35] = multiplier_condition_derivative(self.kind, &m, &dm);
                }
                6 => {
                    jp[..4].copy_from_slice(&dz);
                    jp[5] = multiplier_condition_derivative(self.kind, &m, &dm);
                }
                _ => dm_z[k] = dm,
            }
        }
        if use_flow {
            dm_z[2] = (dm_flow - dm_z[0] * f0[0] - dm_z[1] * f0[1] - dm_z[3] * f0[3]) / f0[2];
        }
        for (k, dm) in dm_z.iter().enumerate() {
            ju[30 + k] = multiplier_condition_derivative(self.kind, &m, dm);
        }
        Ok(())
    }
}

/// The period `t` if positive and finite.
fn check_period(t: f64) -> Result<f64, ContinuationError> {
    if t > 0.0 && t.is_finite() {
        Ok(t)
    } else {
        Err(ContinuationError::Domain(format!(
            "the period must be positive and finite, got {t}"
        )))
    }
}

/// The test functions along a cycle curve: the two `mu_o` edges of the box (terminal,
/// `EP`) and, on a grazing curve, `LO`: `Omega` through the whirl's lift-off line (the
/// stable root's `F_n = 0`, the same `Omega` for every `mu_o`,
/// [`crate::maps::boundaries::lift_off_lines`]; terminal). There the grazing cycle has
/// shrunk onto the equilibrium at `F_n = 0`: the Hopf curve ends on the same line, and
/// continued past it the curve would retrace itself (the cycle family reflected through
/// the equilibrium).
pub struct CycleCurveTests {
    /// The curve kind (its codim-2 tests, [`codim2_names`]).
    pub kind: CycleCurveKind,
    /// The box.
    pub bounds: ParamBox,
    /// The whirl's lift-off line (grazing curves only).
    pub lift_off: Option<f64>,
    /// Whether the short-segment test ([`segment_margin`]) is off (`continue_half` turns it
    /// off for one piece where no jump past the segment change converged).
    segments_off: std::sync::atomic::AtomicBool,
}

impl CycleCurveTests {
    /// The tests of a curve of `kind` for `params` inside `bounds`.
    pub fn new(params: &Params, kind: CycleCurveKind, bounds: ParamBox) -> Self {
        let lift_off = (kind == CycleCurveKind::Grazing)
            .then(|| {
                let base = crate::maps::MapBase::new(*params);
                // The line bounds the stable root wherever that root exists near it (as the
                // maps decide, `lift-off-stable-root`): tried at a few mu_o.
                crate::maps::boundaries::lift_off_lines(params.zeta_b, params.m_b)
                    .into_iter()
                    .map(|l| l.omega)
                    .find(|&w| {
                        (1..20).any(|k| {
                            crate::maps::boundaries::lift_off_on_stable_root(
                                &base,
                                w,
                                0.05 * k as f64,
                            ) == Some(true)
                        })
                    })
            })
            .flatten();
        CycleCurveTests {
            kind,
            bounds,
            lift_off,
            segments_off: std::sync::atomic::AtomicBool::new(false),
        }
    }
}

impl TestFunctions<CycleCurveProblem> for CycleCurveTests {
    fn names(&self) -> Vec<String> {
        let mut v = vec!["EP".to_string(), "EP".to_string()];
        if self.lift_off.is_some() {
            v.push("LO".into());
        }
        v.push(SECTION_ON_SWITCH.into());
        v.push(SHORT_SEGMENT.into());
        if self.kind == CycleCurveKind::Fold {
            v.push("GH".into());
        }
        v.extend(codim2_names(self.kind).iter().map(|s| s.to_string()));
        v
    }
    fn eval(
        &self,
        prob: &CycleCurveProblem,
        u: &[f64],
        p: f64,
        _t: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let mut v = vec![u[5] - self.bounds.mu_o.0, u[5] - self.bounds.mu_o.1];
        if let Some(w) = self.lift_off {
            v.push(p - w);
        }
        v.push(section_margin(prob, u, p)?);
        v.push(
            if self.segments_off.load(std::sync::atomic::Ordering::Relaxed) {
                1.0
            } else {
                segment_margin(prob, u, p)?
            },
        );
        if self.kind == CycleCurveKind::Fold {
            v.push(small_amplitude(prob, u, p)?);
        }
        match self.kind {
            CycleCurveKind::Grazing => {}
            CycleCurveKind::PeriodDoubling => {
                v.extend(degeneracies::pd_curve_tests(&monodromy(prob, u, p)?).0)
            }
            CycleCurveKind::NeimarkSacker => {
                v.extend(degeneracies::ns_curve_tests(&monodromy(prob, u, p)?))
            }
            CycleCurveKind::Fold => {
                v.extend(degeneracies::lpc_curve_tests(&monodromy(prob, u, p)?).0)
            }
        }
        Ok(v)
    }
    /// Every test ends a piece but the codim-2 points, which are labelled on the way.
    fn terminal(&self, k: usize) -> bool {
        let n = self.names().len();
        k + codim2_names(self.kind).len() < n
    }
    /// `PDNS` on a `PD` curve and `LPNS` on an `LPC` curve only where the two other
    /// multipliers are a complex pair.
    fn confirm(&self, k: usize, prob: &CycleCurveProblem, pt: &Point) -> bool {
        match (self.kind, self.names()[k].as_str()) {
            (CycleCurveKind::PeriodDoubling, "PDNS") => {
                monodromy(prob, &pt.u, pt.p).is_ok_and(|m| degeneracies::pd_curve_tests(&m).1)
            }
            (CycleCurveKind::Fold, "LPNS") => {
                monodromy(prob, &pt.u, pt.p).is_ok_and(|m| degeneracies::lpc_curve_tests(&m).1)
            }
            _ => true,
        }
    }
}

/// The codim-2 points labelled along a curve of `kind` ([`degeneracies`]: fold-flip, 1:2
/// resonance and flip-Neimark-Sacker on a `PD` curve; the strong resonances 1:1 to 1:4,
/// fold-NS and flip-NS on an `NS` curve; fold-flip and fold-NS on an `LPC` curve), in the
/// order of their test functions.
pub fn codim2_names(kind: CycleCurveKind) -> &'static [&'static str] {
    match kind {
        CycleCurveKind::Grazing => &[],
        CycleCurveKind::PeriodDoubling => &["LPPD", "R2", "PDNS"],
        CycleCurveKind::NeimarkSacker => &["R1", "R2", "R3", "R4", "LPNS", "PDNS"],
        CycleCurveKind::Fold => &["LPPD", "LPNS"],
    }
}

/// The monodromy (with saltation) of the critical cycle `u = (z0, T, mu_o)` at `Omega = p`,
/// row-major (the residual's variational orbit when it was at the same point).
fn monodromy(prob: &CycleCurveProblem, u: &[f64], p: f64) -> Result<Vec<f64>, ContinuationError> {
    prob.variational_orbit(u, p)?
        .phi
        .map(|m| m.to_vec())
        .ok_or(ContinuationError::Singular)
}

/// Where an `LPC` curve ends near its generalised Hopf point: the orbit's amplitude
/// `|gamma''(0)| (T / 2 pi)^2` (its `gamma_hat` amplitude for a near-harmonic orbit) at
/// this value.
pub const GH_AMPLITUDE: f64 = 0.03;

/// `|gamma''(0)| (T / 2 pi)^2 - GH_AMPLITUDE`, `gamma''(0)` the section crossing's
/// curvature, zero where the orbit has shrunk onto the equilibrium. A fold of cycles is
/// born at a generalised Hopf point of the Hopf curve (Bautin: in the normal form the
/// `LPC` curve is `beta_1 = -beta_2^2 / 4` with the cycle's amplitude `r^2 = beta_2 / 2`,
/// so the curve reaches the `GH` at a distance `O(r^2)` in the parameters), and an `LPC`
/// curve ends there (`GH`, terminal). Not at zero amplitude: there the condition
/// `prod (mu_i - 1)` is `O(r^2)` on every orbit near the Hopf curve (the multiplier of the
/// Hopf pair tends to 1), so Newton's `1e-9` fixes the curve only to about `1e-9 / r^2`
/// (Fig. 6(b): 1.2e-3 off the `GH` at `r = 1e-3`), and past it the curve retraces itself
/// (the family reflected through the equilibrium). At `r = 0.03` the curve is fixed to
/// about `1e-4` (two step sizes give ends `4.5e-5` apart) and the `O(r^2)` distance is
/// about `6e-4` (docs/cycle-curves.md).
fn small_amplitude(prob: &CycleCurveProblem, u: &[f64], p: f64) -> Result<f64, ContinuationError> {
    let mode = prob.variational_orbit(u, p)?.mode_start;
    let (f, _, _) = prob.at_mu(u[5])?.field(p)?.value(mode, &u[..4]);
    let w = u[4] / std::f64::consts::TAU;
    Ok(f[2].abs() * w * w - GH_AMPLITUDE)
}

/// The internal label of the test [`section_margin`] (terminal: the half re-anchors its
/// start, `continue_half`; never a row of the curve).
const SECTION_ON_SWITCH: &str = "section-on-switch";

/// The internal label of the test [`segment_margin`] (terminal: the half jumps the
/// change of the orbit's segment sequence ahead, `jump_segment_change`; never a row).
const SHORT_SEGMENT: &str = "short-segment";

/// Shortest segment (stick or slip reversal) below this fraction of the period ends a
/// piece ([`segment_margin`]).
const SEGMENT_FRACTION: f64 = 2e-3;

/// `d_min - 2e-3 T`, `d_min` the shortest time between consecutive mode switches of the
/// orbit (cyclically; `T` without two switches): negative when a stick or slip-reversal
/// segment has shrunk to `2e-3 T`. Where such a segment vanishes (the orbit's `v_rel`
/// touches 0: the segment sequence changes) the shooting map has a square-root corner
/// (the segment's length goes like the root of the distance): Newton slows, the engine's
/// steps shrink to `1e-7` and the curve creeps (docs/cycle-curves.md, "Kinks and ends").
/// The piece ends here instead, ahead of the corner, and the half jumps it.
fn segment_margin(prob: &CycleCurveProblem, u: &[f64], p: f64) -> Result<f64, ContinuationError> {
    let t = check_period(u[4])?;
    let o = prob.at_mu(u[5])?.orbit(p, &u[..4], t, false)?;
    Ok(shortest_segment(&o, t) - SEGMENT_FRACTION * t)
}

/// The shortest time between consecutive switches of `o` over the period `t`, the last
/// to the first across the period's end included; `t` without two switches.
fn shortest_segment(o: &OrbitEnd, t: f64) -> f64 {
    let s = &o.switches;
    if s.len() < 2 {
        return t;
    }
    let wrap = t - s[s.len() - 1].t + s[0].t;
    s.windows(2).map(|w| w[1].t - w[0].t).fold(wrap, f64::min)
}

/// `|v_rel(z0)| - 1e-3 (1 + |Omega R/delta|)`: negative when the shooting's start is
/// close to the switching surface `v_rel = 0`, i.e. a slip reversal close to the section
/// `gamma' = Omega` (`reanchor`).
fn section_margin(prob: &CycleCurveProblem, u: &[f64], p: f64) -> Result<f64, ContinuationError> {
    let f = prob.at_mu(u[5])?.field(p)?;
    let scale = 1.0 + (p * f.params().r_over_delta).abs();
    Ok(f.v_rel(&u[..4]).abs() - 1e-3 * scale)
}

/// The special point of kind `kind` nearest `from.0` on the cycle branch at `mu_o =
/// from.1`, continued in `Omega` inside the box from the whirl's Hopf point nearest
/// `from.0`: `(u = [z0, T, mu_o], Omega)`.
pub fn find_cycle_start(
    params: Params,
    kind: CycleCurveKind,
    from: (f64, f64),
    bounds: &ParamBox,
    settings: &Settings,
) -> Result<(Vec<f64>, f64), ContinuationError> {
    let prob = CycleCurveProblem::new(params, kind);
    let sys = prob.at_mu(from.1)?;
    let reach = bounds.omega.1 - bounds.omega.0;
    let h = nearest_hopf(&sys, from.0, reach, 0.01, 1e-12)
        .filter(|h| h.p >= bounds.omega.0 && h.p <= bounds.omega.1)
        .ok_or_else(|| {
            ContinuationError::Domain(format!(
                "the forward whirl at mu_o = {} has no Hopf point in Omega inside [{}, {}]",
                from.1, bounds.omega.0, bounds.omega.1
            ))
        })?;
    let start = start_at_hopf(&sys, &h, 0.05)?;
    let set = Settings {
        p_min: bounds.omega.0,
        p_max: bounds.omega.1,
        ..*settings
    };
    let b = continue_cycles(&sys, &start, &set)?;
    let mut candidates: Vec<(Vec<f64>, f64)> = b
        .points
        .iter()
        .filter(|q| q.label == kind.label())
        .map(|q| (q.u.clone(), q.p))
        .collect();
    if kind == CycleCurveKind::NeimarkSacker {
        // The doubled orbits born at the branch's PD points (Fig. 7(b): NS on those).
        for q in b.points.iter().filter(|q| q.label == "PD") {
            let Ok(s2) = start_at_pd(&sys, &q.u, q.p, 0.02) else {
                continue;
            };
            if let Ok(b2) = continue_cycles(&sys, &s2, &set) {
                candidates.extend(
                    b2.points
                        .iter()
                        .filter(|q| q.label == "NS")
                        .map(|q| (q.u.clone(), q.p)),
                );
            }
        }
    }
    let best = candidates
        .into_iter()
        .min_by(|a, c| (a.1 - from.0).abs().total_cmp(&(c.1 - from.0).abs()))
        .ok_or_else(|| {
            ContinuationError::Domain(format!(
                "the cycle branch from the Hopf point Omega = {:.6} at mu_o = {} has no {} point in the box",
                h.p,
                from.1,
                kind.label()
            ))
        })?;
    let mut u = best.0;
    u.push(from.1);
    Ok((u, best.1))
}

/// One point of a cycle curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleCurvePoint {
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Empty, `EP` (or `LO`) at an end, or a codim-2 point's label.
    pub label: String,
    /// `(z0, T)` of the critical cycle.
    pub u: Vec<f64>,
    /// The condition `g` there (0 to Newton's tolerance).
    pub condition: f64,
}

/// A codim-2 point on a cycle curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleCurveSpecial {
    /// `LPPD`, `R2`, `PDNS` (`PD` curve), `R1`..`R4`, `LPNS`, `PDNS` (`NS` curve), `LPPD`,
    /// `LPNS` (`LPC` curve), or `GH`, the end of an `LPC` curve at a generalised Hopf point.
    pub label: String,
    /// Drive speed.
    pub omega: f64,
    /// Friction coefficient.
    pub mu_o: f64,
    /// Index in [`CycleCurve::points`].
    pub index: usize,
    /// Whether the zero was located to the engine's `locate_tol`.
    pub located: bool,
    /// The non-trivial Floquet multipliers there `(re, im)`, by decreasing modulus.
    pub multipliers: Vec<(f64, f64)>,
}

/// A two-parameter curve of cycle bifurcations.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CycleCurve {
    /// The kind.
    pub kind: CycleCurveKind,
    /// The start `(Omega, mu_o)`.
    pub start: (f64, f64),
    /// Points in order (the backward half reversed, then the forward).
    pub points: Vec<CycleCurvePoint>,
    /// The codim-2 points located along it ([`codim2_names`]), in curve order.
    pub specials: Vec<CycleCurveSpecial>,
    /// Where the curve crossed a kink of its defining system (a change of the orbit's
    /// segment sequence), in curve order.
    pub kinks: Vec<CurveKink>,
    /// Whether the curve closed.
    pub closed: bool,
    /// How the halves ended (backward, forward), as text.
    pub ends: Vec<String>,
    /// The box.
    pub bounds: ParamBox,
    /// The continuation settings.
    pub settings: Settings,
}

/// The engine settings of the cycle curves (as `continue cycles`): `ds` 0.02, `ds_max` 0.1,
/// at most 400 points, Newton tolerances 1e-9 (the shooting residual holds the orbit
/// integration's error, about `1e-10`).
pub fn cycle_curve_settings() -> Settings {
    Settings {
        ds: 0.02,
        ds_max: 0.1,
        max_points: 400,
        newton_tol: 1e-9,
        step_tol: 1e-9,
        ..Settings::default()
    }
}

/// Continue the curve of `kind` through the special point nearest `from`, both ways, inside
/// `bounds` (Newton tolerances at least `1e-9`: the shooting residual holds the orbit
/// integration's error, about `1e-10`).
pub fn run_cycle_curve(
    params: Params,
    kind: CycleCurveKind,
    from: (f64, f64),
    bounds: ParamBox,
    settings: &Settings,
) -> Result<CycleCurve, ContinuationError> {
    let (u, w) = find_cycle_start(params, kind, from, &bounds, settings)?;
    cycle_curve_from(params, kind, u, w, bounds, settings)
}

/// The grazing curves of the cycles born on the Hopf curve(s) through `seeds` (points of a
/// continued Hopf curve, e.g. [`super::curves_through`]'s): at each seed's `mu_o` the cycle
/// branch is continued from the whirl's Hopf point at the seed's `Omega` and its `GR` nearest
/// that Hopf point starts a grazing curve ([`run_cycle_curve`]), unless that `GR` lies within
/// `cover` (a fraction of the box's sides) of a grazing curve found already; at most
/// `max_curves`. Seeds without a Hopf point or without a `GR` on their branch are skipped.
pub fn grazing_curves_from_hopf(
    params: Params,
    seeds: &[(f64, f64)],
    bounds: ParamBox,
    settings: &Settings,
    cover: f64,
    max_curves: usize,
) -> Vec<CycleCurve> {
    let kind = CycleCurveKind::Grazing;
    let mut out: Vec<CycleCurve> = Vec::new();
    for &q in seeds {
        if out.len() >= max_curves {
            break;
        }
        let Ok((u, w)) = find_cycle_start(params, kind, q, &bounds, settings) else {
            continue;
        };
        let covered = out.iter().any(|c| {
            let p: Vec<(f64, f64)> = c.points.iter().map(|p| (p.omega, p.mu_o)).collect();
            super::near_polyline(&p, &bounds, (w, u[5]), cover)
        });
        if covered {
            continue;
        }
        if let Ok(c) = cycle_curve_from(params, kind, u, w, bounds, settings) {
            out.push(c);
        }
    }
    out
}

/// Continue the curve of `kind` both ways from its point `(u = [z0, T, mu_o], Omega = w)`.
pub fn cycle_curve_from(
    params: Params,
    kind: CycleCurveKind,
    u: Vec<f64>,
    w: f64,
    bounds: ParamBox,
    settings: &Settings,
) -> Result<CycleCurve, ContinuationError> {
    let prob = CycleCurveProblem::new(params, kind);
    let tests = CycleCurveTests::new(&params, kind, bounds);
    let set = Settings {
        p_min: bounds.omega.0,
        p_max: bounds.omega.1,
        newton_tol: settings.newton_tol.max(1e-9),
        step_tol: settings.step_tol.max(1e-9),
        ..*settings
    };
    let start = Start {
        u: u.clone(),
        p: w,
        tangent: None,
    };
    let run = |dir: f64| {
        continue_half(
            &prob,
            &tests,
            &start,
            &Settings {
                direction: dir,
                ..set
            },
        )
    };
    let fwd = run(1.0)?;
    let back = if fwd.end == EndReason::Closed {
        None
    } else {
        Some(run(-1.0)?)
    };
    let mut kinks = Vec::new();
    let point = |q: &Point| CycleCurvePoint {
        omega: q.p,
        mu_o: q.u[5],
        label: String::new(),
        u: q.u[..5].to_vec(),
        condition: prob.condition(&q.u, q.p).unwrap_or(f64::NAN),
    };
    let mut points = Vec::new();
    let mut ends = Vec::new();
    let mut specials = Vec::new();
    let special = |points: &[CycleCurvePoint], i: usize, label: &str, located: bool| {
        let q = &points[i];
        let mut u = q.u.clone();
        u.push(q.mu_o);
        CycleCurveSpecial {
            label: label.to_string(),
            omega: q.omega,
            mu_o: q.mu_o,
            index: i,
            located,
            multipliers: monodromy(&prob, &u, q.omega)
                .map(|m| floquet(&m, 4, true).nontrivial())
                .unwrap_or_default(),
        }
    };
    if let Some(b) = &back {
        let n = b.points.len();
        points.extend(b.points.iter().rev().map(point));
        specials.extend(
            b.specials
                .iter()
                .rev()
                .map(|(i, l, located)| special(&points, n - 1 - i, l, *located)),
        );
        // A kink at index i of the half (its first point past the kink) lies between the
        // curve's points n - 1 - i and n - i.
        kinks.extend(
            b.kinks
                .iter()
                .rev()
                .map(|k| kink_at(&prob, &points, n - 1 - k.index, &k.jump)),
        );
        ends.push(end_text(&b.end));
    }
    let skip = usize::from(back.is_some());
    let off = points.len();
    points.extend(fwd.points.iter().skip(skip).map(point));
    specials.extend(
        fwd.specials
            .iter()
            .filter(|s| s.0 >= skip)
            .map(|(i, l, located)| special(&points, off + i - skip, l, *located)),
    );
    for s in &specials {
        points[s.index].label = s.label.clone();
    }
    kinks.extend(
        fwd.kinks
            .iter()
            .map(|k| kink_at(&prob, &points, off + k.index - skip - 1, &k.jump)),
    );
    ends.push(end_text(&fwd.end));
    let last = points.len() - 1;
    let end_label = |e: &EndReason| match e {
        EndReason::Terminal { label } => label.clone(),
        _ => "EP".to_string(),
    };
    if fwd.end != EndReason::Closed {
        points[0].label = back
            .as_ref()
            .map(|b| end_label(&b.end))
            .unwrap_or("EP".into());
        points[last].label = end_label(&fwd.end);
    }
    Ok(CycleCurve {
        kind,
        start: (w, u[5]),
        points,
        specials,
        kinks,
        closed: fwd.end == EndReason::Closed,
        ends,
        bounds,
        settings: set,
    })
}

/// A kink crossed by a cycle curve: between its points `index` and `index + 1` the step
/// halving stalled (the engine's reason in `reason`) and the curve was restarted past it
/// (`continue_half`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveKink {
    /// The last point before the kink (index into the curve's points, in curve order).
    pub index: usize,
    /// Why the step failed there.
    pub reason: String,
    /// The parameter stepped at fixed other: `omega` or `mu_o` (by `step`); or `section`:
    /// the shooting's start moved along the same orbit by the time `step`, off a slip
    /// reversal (`reanchor`).
    pub stepped: String,
    /// The step.
    pub step: f64,
    /// Mode switches per period of the critical orbit before and after.
    pub switches: (usize, usize),
    /// Largest modulus of the non-trivial multipliers before and after.
    pub max_multiplier: (f64, f64),
}

/// How a kink was jumped (see `continue_half`).
#[derive(Clone, Debug, PartialEq)]
struct Jump {
    reason: String,
    stepped: &'static str,
    step: f64,
}

/// A kink in a half: the index (in the half's points) of its first point past the kink.
struct HalfKink {
    index: usize,
    jump: Jump,
}

/// One half of a curve, with its kinks and its codim-2 points (index into `points`,
/// label, located).
struct Half {
    points: Vec<Point>,
    kinks: Vec<HalfKink>,
    specials: Vec<(usize, String, bool)>,
    end: EndReason,
}

/// Parameter steps tried, smallest first, to jump a kink of a curve (as on a cycle
/// branch).
const KINK_STEPS: [f64; 4] = [1e-4, 1e-3, 1e-2, 3e-2];

/// At most this many kinks jumped per half.
const MAX_KINKS: usize = 6;

/// One half of a curve from `start`: where a step fails (the engine's step halving stalls
/// at a kink of the shooting map, e.g. the onset of a slip reversal, where the number of
/// mode switches per period changes), the curve is restarted past the kink: the parameter
/// that moved most over the last steps (`Omega` or `mu_o`) is stepped by [`KINK_STEPS`]
/// beyond the last point, the other solved by Newton from the last point (the same
/// defining system, so the new point is on the curve to Newton's tolerance), and the
/// continuation goes on from there along the secant (at most [`MAX_KINKS`] times).
fn continue_half(
    prob: &CycleCurveProblem,
    tests: &CycleCurveTests,
    start: &Start,
    set: &Settings,
) -> Result<Half, ContinuationError> {
    let mut half = Half {
        points: Vec::new(),
        kinks: Vec::new(),
        specials: Vec::new(),
        end: EndReason::MaxPoints,
    };
    let mut start = start.clone();
    tests
        .segments_off
        .store(false, std::sync::atomic::Ordering::Relaxed);
    loop {
        let piece_set = Settings {
            max_points: set.max_points.saturating_sub(half.points.len()).max(2),
            ..*set
        };
        let b = continue_branch(prob, tests, &start, &piece_set)?;
        let first_new = half.points.len();
        half.specials.extend(
            b.specials
                .iter()
                .filter(|s| s.label == "GH" || codim2_names(tests.kind).contains(&s.label.as_str()))
                .map(|s| (first_new + s.after + 1, s.label.clone(), s.located)),
        );
        half.points.extend(b.points);
        half.end = b.end;
        // The engine tests closure against its piece's first point only: after a kink,
        // against the half's start too.
        if first_new > 0 {
            if let Some(i) = returns_to_start(&half.points, first_new) {
                half.points.truncate(i + 1);
                half.end = EndReason::Closed;
                break;
            }
        }
        if let Some(i) = tests.lift_off.and_then(|w| touches(&half.points, w)) {
            half.points.truncate(i + 1);
            half.end = EndReason::Terminal { label: "LO".into() };
            break;
        }
        let on_switch =
            matches!(&half.end, EndReason::Terminal { label } if label == SECTION_ON_SWITCH);
        let short = matches!(&half.end, EndReason::Terminal { label } if label == SHORT_SEGMENT);
        if short {
            if half.kinks.len() >= MAX_KINKS {
                break;
            }
            let Some((next, stepped, step)) =
                jump_segment_change(prob, &half.points, &tests.bounds)
            else {
                // No jump converged: on from the last point without the test, as before
                // it (a failed step there jumps the kink by `jump_curve_kink`).
                let Some(a) = half.points.pop() else { break };
                tests
                    .segments_off
                    .store(true, std::sync::atomic::Ordering::Relaxed);
                start = Start {
                    u: a.u,
                    p: a.p,
                    tangent: Some(a.tangent),
                };
                continue;
            };
            half.kinks.push(HalfKink {
                index: half.points.len(),
                jump: Jump {
                    reason: "a segment of the orbit shrank to 2e-3 of the period (the segment sequence changes ahead)".into(),
                    stepped,
                    step,
                },
            });
            start = next;
            continue;
        }
        let (reason, ds) = match &half.end {
            EndReason::StepFailed { reason, ds } => (reason.clone(), *ds),
            _ if on_switch => (
                "the shooting's start reached a slip reversal".to_string(),
                0.0,
            ),
            _ => break,
        };
        // A failed step on the lift-off line: the cycle has shrunk onto the equilibrium.
        let last_p = half.points.last().map(|q| q.p).unwrap_or(f64::NAN);
        if tests.lift_off.is_some_and(|w| (last_p - w).abs() < 1e-4) {
            half.end = EndReason::Terminal { label: "LO".into() };
            break;
        }
        if half.kinks.len() >= MAX_KINKS || half.points.len() < 2 {
            break;
        }
        let jump = reanchor(prob, &half.points, on_switch)
            .or_else(|| jump_curve_kink(prob, &half.points, &tests.bounds));
        let Some((next, stepped, step)) = jump else {
            half.end = EndReason::StepFailed {
                ds,
                reason: format!("{reason}{}", end_diagnosis(prob, &half.points)),
            };
            break;
        };
        half.kinks.push(HalfKink {
            index: half.points.len(),
            jump: Jump {
                reason,
                stepped,
                step,
            },
        });
        tests
            .segments_off
            .store(false, std::sync::atomic::Ordering::Relaxed);
        start = next;
    }
    let len = half.points.len();
    half.specials.retain(|s| s.0 < len);
    Ok(half)
}

/// The first point from `from` on at which the half returns to its start `points[0]`:
/// within half the step that reached it in `(Omega, mu_o, T)` (the start `z0` may have
/// moved along the orbit at a re-anchoring), heading the same way in `(Omega, mu_o)`.
pub fn returns_to_start(points: &[Point], from: usize) -> Option<usize> {
    let key = |q: &Point| [q.p, q.u[5], q.u[4]];
    let dir = |q: &Point| [q.tangent[6], q.tangent[5]];
    let (k0, d0) = (key(&points[0]), dir(&points[0]));
    (from.max(1)..points.len()).find(|&i| {
        let q = &points[i];
        let k = key(q);
        let dist = (0..3).map(|j| (k[j] - k0[j]).powi(2)).sum::<f64>().sqrt();
        let d = dir(q);
        q.ds > 0.0 && dist < 0.5 * q.ds && d[0] * d0[0] + d[1] * d0[1] > 0.0
    })
}

/// A start at another point of the same orbit where the step failed because the
/// shooting's start sits on a slip reversal (a switch within `1e-3 T` of `t = 0` or
/// `T`): there the section `gamma' = Omega` meets the corner of `gamma'` at the switch,
/// its two crossings (a maximum and a minimum of `gamma - Omega tau`) merge, and the
/// phase condition folds although the orbit goes on (docs/cycle-curves.md, upper end).
/// The start moves to the crossing of `gamma' = Omega` farthest from every switch (the
/// defining system is unchanged: any such crossing satisfies the phase condition), the
/// continuation restarts there, heading as before in `Omega`. `None` if the start is
/// not on a switch or no crossing lies farther from the switches.
fn reanchor(
    prob: &CycleCurveProblem,
    points: &[Point],
    on_switch: bool,
) -> Option<(Start, &'static str, f64)> {
    let a = points.last()?;
    let t = a.u[4];
    let o = prob
        .at_mu(a.u[5])
        .ok()?
        .orbit(a.p, &a.u[..4], t, false)
        .ok()?;
    let gap = |tc: f64| {
        o.switches
            .iter()
            .map(|s| {
                let d = (s.t - tc).rem_euclid(t);
                d.min(t - d)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let d0 = gap(0.0);
    if !(on_switch || d0 < 1e-3 * t) || a.tangent[6].abs() < 1e-3 {
        return None;
    }
    let best = o
        .sections
        .iter()
        .filter(|c| c.t.min(t - c.t) > 1e-3 * t)
        .max_by(|x, y| gap(x.t).total_cmp(&gap(y.t)))?;
    if gap(best.t) < 10.0 * d0.max(1e-6 * t) {
        return None;
    }
    let mut u = best.z.to_vec();
    u.extend_from_slice(&a.u[4..6]);
    // The tangent there, heading as the last one in Omega.
    let mut x = u.clone();
    x.push(a.p);
    let tangent = null_tangent(prob, &x, a.tangent[6].signum()).ok()?;
    Some((
        Start {
            u,
            p: a.p,
            tangent: Some(tangent),
        },
        "section",
        best.t,
    ))
}

/// Why a curve's half could not go on, as found at its last point: two interior minima of
/// `F_n` both at zero (within `1e-6`) is a double grazing, where the orbit's smallest `F_n`
/// changes its minimiser and `min_t F_n` has a corner (a codim-2 point of the grazing
/// curve: the in-contact boundary turns onto the zero set of the other minimum).
fn end_diagnosis(prob: &CycleCurveProblem, points: &[Point]) -> String {
    let Some(a) = points.last() else {
        return String::new();
    };
    let Ok(o) = prob
        .at_mu(a.u[5])
        .and_then(|s| s.orbit(a.p, &a.u[..4], a.u[4], false))
    else {
        return String::new();
    };
    let zeros: Vec<&(f64, f64)> = o.f_n_minima.iter().filter(|m| m.1.abs() < 1e-6).collect();
    if prob.kind == CycleCurveKind::Grazing && zeros.len() >= 2 {
        format!(
            "; double grazing: two interior minima of F_n at 0 (F_n = {:.2e} at t = {:.6}, {:.2e} at t = {:.6})",
            zeros[0].1, zeros[0].0, zeros[1].1, zeros[1].0
        )
    } else {
        String::new()
    }
}

/// The first point where the curve touches the lift-off line `Omega = w` and turns back
/// (within `1e-4` of it, `Omega` extremal there): the grazing cycle has shrunk onto the
/// equilibrium at `F_n = 0`, and the curve would retrace itself past it without `Omega - w`
/// changing sign (so the engine's terminal test does not see it).
fn touches(points: &[Point], w: f64) -> Option<usize> {
    (1..points.len().saturating_sub(1)).find(|&i| {
        let (a, b, c) = (points[i - 1].p, points[i].p, points[i + 1].p);
        (b - w).abs() < 1e-4 && (b - a) * (c - b) <= 0.0
    })
}

/// The system with `Omega` and `mu_o` exchanged: unknowns `[z0, T, Omega]`, parameter
/// `mu_o`.
type InMu<'a> = SwapLast<'a, CycleCurveProblem>;

/// The curve's last point and its move `(dOmega, dmu_o)` from the latest earlier point
/// that lies more than `min_move` away from it (in the larger of the two).
fn last_move(points: &[Point], min_move: f64) -> Option<(&Point, f64, f64)> {
    let a = points.last()?;
    let moved = |q: &Point| (q.p - a.p).abs().max((q.u[5] - a.u[5]).abs());
    let b = points.iter().rev().find(|q| moved(q) > min_move)?;
    Some((a, a.p - b.p, a.u[5] - b.u[5]))
}

/// What [`step_and_solve`] found.
enum Stepped {
    /// The stepped parameter left the box.
    OutOfBox,
    /// Newton did not converge, or the other parameter it solved for left the box.
    Failed,
    /// The point `(u, Omega)`.
    Solved(Vec<f64>, f64),
}

/// From the last point `a`, step the parameter `Omega` (`omega_first`) or `mu_o` by `dp`
/// on in the direction of the last move `(dw, dm)` and solve the defining system for the
/// rest by Newton at that value (tolerance 1e-9, the curve's: the condition holds the
/// orbit integration's error): the step of [`jump_curve_kink`] and
/// [`jump_segment_change`].
fn step_and_solve(
    prob: &CycleCurveProblem,
    a: &Point,
    (dw, dm): (f64, f64),
    omega_first: bool,
    dp: f64,
    bounds: &ParamBox,
) -> Stepped {
    let inside = |w: f64, m: f64| {
        w >= bounds.omega.0
            && w <= bounds.omega.1
            && m > bounds.mu_o.0.max(0.0)
            && m <= bounds.mu_o.1
    };
    let (tol, iters) = (1e-9, 12);
    let solved = if omega_first {
        let w = a.p + dw.signum() * dp;
        if !inside(w, a.u[5]) {
            return Stepped::OutOfBox;
        }
        newton_fixed_p(prob, &a.u, w, tol, iters)
            .ok()
            .map(|(u, _)| (u, w))
    } else {
        let m = a.u[5] + dm.signum() * dp;
        if !inside(a.p, m) {
            return Stepped::OutOfBox;
        }
        let (v, _) = InMu::swap(&a.u, a.p);
        newton_fixed_p(&SwapLast(prob), &v, m, tol, iters)
            .ok()
            .map(|(v, _)| InMu::swap(&v, m))
    };
    match solved {
        Some((u, w)) if inside(w, u[5]) => Stepped::Solved(u, w),
        _ => Stepped::Failed,
    }
}

/// A start past a kink (see `continue_half`): the point, which parameter was stepped and
/// by how much; `None` if no step of [`KINK_STEPS`] converges inside the box.
fn jump_curve_kink(
    prob: &CycleCurveProblem,
    points: &[Point],
    bounds: &ParamBox,
) -> Option<(Start, &'static str, f64)> {
    let (a, dw, dm) = last_move(points, 1e-4)?;
    for omega_first in [dw.abs() >= dm.abs(), dw.abs() < dm.abs()] {
        for dp in KINK_STEPS {
            let Stepped::Solved(u, w) = step_and_solve(prob, a, (dw, dm), omega_first, dp, bounds)
            else {
                continue;
            };
            let mut t: Vec<f64> = u.iter().zip(&a.u).map(|(x, y)| x - y).collect();
            t.push(w - a.p);
            let l = t.iter().map(|v| v * v).sum::<f64>().sqrt();
            if l.is_nan() || l <= 0.0 {
                continue;
            }
            t.iter_mut().for_each(|v| *v /= l);
            let name = if omega_first { "omega" } else { "mu_o" };
            return Some((
                Start {
                    u,
                    p: w,
                    tangent: Some(t),
                },
                name,
                dp,
            ));
        }
    }
    None
}

/// Steps tried, smallest first, to jump past a change of the segment sequence
/// ([`jump_segment_change`]).
const SEGMENT_STEPS: [f64; 7] = [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1];

/// A start past the change of segment sequence ahead of the last point (its shortest
/// segment at `2e-3 T`, [`segment_margin`]): the parameter that moved most over the last
/// steps is stepped by [`SEGMENT_STEPS`] on, the rest solved by Newton at that value (the
/// same defining system: the new point is on the curve to Newton's tolerance), until the
/// orbit there has no segment shorter than `2e-3 T` (the segment has vanished, or grown
/// past the threshold); the tangent there is the null vector of the Jacobian, heading
/// as the step (not the secant across the corner, which can differ from it by more than
/// the engine's `max_turn`).
fn jump_segment_change(
    prob: &CycleCurveProblem,
    points: &[Point],
    bounds: &ParamBox,
) -> Option<(Start, &'static str, f64)> {
    let (a, dw, dm) = last_move(points, 1e-6)?;
    let omega_first = dw.abs() >= dm.abs();
    for dp in SEGMENT_STEPS {
        let (u, w) = match step_and_solve(prob, a, (dw, dm), omega_first, dp, bounds) {
            Stepped::OutOfBox => return None,
            Stepped::Failed => continue,
            Stepped::Solved(u, w) => (u, w),
        };
        if !matches!(segment_margin(prob, &u, w), Ok(g) if g > 0.0) {
            continue;
        }
        let secant: Vec<f64> = u
            .iter()
            .zip(&a.u)
            .map(|(x, y)| x - y)
            .chain([w - a.p])
            .collect();
        let mut x = u.clone();
        x.push(w);
        let mut t = null_tangent(prob, &x, 1.0).ok()?;
        if t.iter().zip(&secant).map(|(p, q)| p * q).sum::<f64>() < 0.0 {
            t.iter_mut().for_each(|v| *v = -*v);
        }
        let name = if omega_first { "omega" } else { "mu_o" };
        return Some((
            Start {
                u,
                p: w,
                tangent: Some(t),
            },
            name,
            dp,
        ));
    }
    None
}

/// The kink between the curve's points `i` and `i + 1`, with the orbits' switch counts
/// and largest multipliers on either side.
fn kink_at(prob: &CycleCurveProblem, points: &[CycleCurvePoint], i: usize, j: &Jump) -> CurveKink {
    let at = |q: &CycleCurvePoint| -> (usize, f64) {
        let mut u = q.u.clone();
        u.push(q.mu_o);
        prob.at_mu(q.mu_o)
            .and_then(|sys| sys.orbit(q.omega, &u[..4], u[4], true))
            .map(|o| {
                let m = o
                    .phi
                    .map(|m| max_nontrivial(&Matrix4::from_row_slice(&m)))
                    .unwrap_or(f64::NAN);
                (o.switches.len(), m)
            })
            .unwrap_or((usize::MAX, f64::NAN))
    };
    let (a, b) = (at(&points[i]), at(&points[(i + 1).min(points.len() - 1)]));
    CurveKink {
        index: i,
        reason: j.reason.clone(),
        stepped: j.stepped.to_string(),
        step: j.step,
        switches: (a.0, b.0),
        max_multiplier: (a.1, b.1),
    }
}

/// The largest modulus among the multipliers of `m` but the one nearest 1 (the trivial
/// multiplier of an autonomous orbit).
fn max_nontrivial(m: &Matrix4<f64>) -> f64 {
    let ev = m.complex_eigenvalues();
    let mut v: Vec<(f64, f64)> = ev
        .iter()
        .map(|c| ((c - nalgebra::Complex::new(1.0, 0.0)).norm(), c.norm()))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.iter().skip(1).map(|x| x.1).fold(0.0, f64::max)
}
