//! Single shooting for a periodic orbit of an autonomous flow as a
//! [`ContinuationProblem`]: unknowns `u = (z0, T)`, equations
//!
//! ```text
//! phi_T(z0; p) - z0 = 0      (n equations)
//! s(z0; p)          = 0      (the phase condition, fixing the point on the orbit)
//! ```
//!
//! `dF/du = [[M - I, f(phi_T(z0))], [grad s, 0]]` with the monodromy `M` from the
//! variational equations (analytic in `z0` and `T`); `dF/dp` by central differences.

use super::super::{ContinuationError, ContinuationProblem};
use crate::stability::solve_dense;

/// The flow map over a time `T` and its derivative.
#[derive(Clone, Debug)]
pub struct FlowMap {
    /// `phi_T(z0)`.
    pub z: Vec<f64>,
    /// `d phi_T / d z0`, row-major `n x n`, when asked for.
    pub phi: Option<Vec<f64>>,
    /// The field at `phi_T(z0)`: `d phi_T / d T`.
    pub f_end: Vec<f64>,
}

/// An autonomous flow with a phase condition, depending on one parameter.
pub trait PeriodicFlow {
    /// Number of states `n`.
    fn dim(&self) -> usize;
    /// The flow map over `t` from `z0` at parameter `p`; `variational` asks for its
    /// derivative.
    fn flow(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError>;
    /// The phase condition `s(z0; p)` and its gradient in `z0`.
    fn phase(&self, p: f64, z0: &[f64]) -> (f64, Vec<f64>);
    /// Whether a branch of this flow's cycles is corrected by Broyden's method
    /// ([`ContinuationProblem::prefers_quasi_newton`]). Default: no (Newton).
    fn quasi_newton(&self) -> bool {
        false
    }
}

/// Single shooting on a [`PeriodicFlow`]: `n + 1` unknowns `(z0, T)`.
#[derive(Clone, Debug)]
pub struct Shooting<S>(pub S);

impl<S: PeriodicFlow> Shooting<S> {
    fn check(&self, u: &[f64]) -> Result<f64, ContinuationError> {
        let t = u[self.0.dim()];
        if !(t > 0.0 && t.is_finite()) {
            return Err(ContinuationError::Domain(format!(
                "the period must be positive and finite, got {t}"
            )));
        }
        Ok(t)
    }

    /// `dF/du` alone (row-major `(n + 1) x (n + 1)`): the monodromy, the field at the end
    /// and the phase condition's gradient, from one variational orbit.
    pub fn jacobian_u(&self, u: &[f64], p: f64, ju: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.0.dim();
        let m = n + 1;
        let t = self.check(u)?;
        let fm = self.0.flow(p, &u[..n], t, true)?;
        let phi = fm.phi.as_ref().ok_or(ContinuationError::Singular)?;
        for i in 0..n {
            for j in 0..n {
                ju[i * m + j] = phi[i * n + j] - if i == j { 1.0 } else { 0.0 };
            }
            ju[i * m + n] = fm.f_end[i];
        }
        let (_, grad) = self.0.phase(p, &u[..n]);
        ju[n * m..n * m + n].copy_from_slice(&grad);
        ju[n * m + n] = 0.0;
        Ok(())
    }
}

impl<S: PeriodicFlow> ContinuationProblem for Shooting<S> {
    fn dim(&self) -> usize {
        self.0.dim() + 1
    }

    /// A residual is one orbit, a Jacobian a variational orbit and two more orbits: as the
    /// flow says ([`PeriodicFlow::quasi_newton`]).
    fn prefers_quasi_newton(&self) -> bool {
        self.0.quasi_newton()
    }

    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        let n = self.0.dim();
        let t = self.check(u)?;
        let fm = self.0.flow(p, &u[..n], t, false)?;
        for i in 0..n {
            out[i] = fm.z[i] - u[i];
        }
        out[n] = self.0.phase(p, &u[..n]).0;
        Ok(())
    }

    fn jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        self.jacobian_u(u, p, ju)?;
        let m = self.0.dim() + 1;
        // dF/dp: central differences, h = eps^(1/3) max(|p|, 1).
        let h = f64::EPSILON.cbrt() * p.abs().max(1.0);
        let (mut fp, mut fmn) = (vec![0.0; m], vec![0.0; m]);
        self.residual(u, p + h, &mut fp)?;
        self.residual(u, p - h, &mut fmn)?;
        for i in 0..m {
            jp[i] = (fp[i] - fmn[i]) / (2.0 * h);
        }
        Ok(())
    }
}

/// Newton's method on `F(u, p) = 0` at fixed `p` (square `dF/du`), until the step is below
/// `tol (1 + |u|)`. Returns the solution and the number of iterations.
pub fn newton_fixed_p<P: ContinuationProblem + ?Sized>(
    prob: &P,
    u0: &[f64],
    p: f64,
    tol: f64,
    max_iter: usize,
) -> Result<(Vec<f64>, usize), ContinuationError> {
    let n = prob.dim();
    let mut u = u0.to_vec();
    let (mut ju, mut jp, mut f) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
    for it in 1..=max_iter {
        prob.residual(&u, p, &mut f)?;
        prob.jacobian(&u, p, &mut ju, &mut jp)?;
        let neg: Vec<f64> = f.iter().map(|x| -x).collect();
        let du = solve_dense(&ju, &neg, n).ok_or(ContinuationError::Singular)?;
        let norm_u = u.iter().map(|x| x * x).sum::<f64>().sqrt();
        let norm_du = du.iter().map(|x| x * x).sum::<f64>().sqrt();
        for i in 0..n {
            u[i] += du[i];
        }
        if !norm_du.is_finite() {
            break;
        }
        if norm_du <= tol * (1.0 + norm_u) {
            return Ok((u, it));
        }
    }
    prob.residual(&u, p, &mut f)?;
    Err(ContinuationError::NoConvergence {
        iterations: max_iter,
        residual: f.iter().map(|x| x * x).sum::<f64>().sqrt(),
    })
}
