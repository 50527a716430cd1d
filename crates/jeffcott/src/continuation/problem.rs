//! The problem a continuation engine follows: `n` equations `F(u, p) = 0` in `n` unknowns `u`
//! and one parameter `p`, with the Jacobians `dF/du` and `dF/dp`.
//!
//! Equilibria (`F = f(z, p)`), periodic orbits by shooting (`F = phi_T(z0) - z0` plus a phase
//! condition, the period among the unknowns) and codim-2 defining systems (a Hopf or fold
//! condition appended, the second parameter among the unknowns) all implement it, so one
//! pseudo-arclength engine serves every kind of branch.

use std::fmt;

/// Why a residual or Jacobian could not be evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum ContinuationError {
    /// The point is outside the problem's domain (e.g. `F_n <= 0`: the contact branch has
    /// ended, or invalid parameters), with the reason.
    Domain(String),
    /// An integration inside the residual (shooting) failed, with the solver's message.
    Solver(String),
    /// A Newton iteration did not converge, with the last residual norm.
    NoConvergence { iterations: usize, residual: f64 },
    /// A linear system was singular.
    Singular,
}

impl fmt::Display for ContinuationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ContinuationError::Domain(why) => write!(f, "outside the domain: {why}"),
            ContinuationError::Solver(why) => write!(f, "integration failed: {why}"),
            ContinuationError::NoConvergence {
                iterations,
                residual,
            } => write!(
                f,
                "Newton did not converge in {iterations} iterations (residual {residual:e})"
            ),
            ContinuationError::Singular => write!(f, "singular linear system"),
        }
    }
}

impl std::error::Error for ContinuationError {}

/// `n` equations `F(u, p) = 0` in `n` unknowns `u` and a scalar parameter `p`.
pub trait ContinuationProblem {
    /// Number of unknowns `n` (the parameter not counted), also the number of equations.
    fn dim(&self) -> usize;

    /// `F(u, p)` into `out` (length `n`).
    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError>;

    /// Whether the continuation's corrector should run Broyden's quasi-Newton iterations
    /// from the Jacobian of the point a step starts from (a failed step is halved, Newton
    /// only for the last try; with a parabolic predictor and a bracket-closing secant when
    /// locating: [`crate::continuation::arclength`]): for problems whose Jacobian costs
    /// many residuals (shooting: a variational orbit and two more orbits for `dF/dp`,
    /// against one orbit). Default: no (Newton, the tangent predictor).
    fn prefers_quasi_newton(&self) -> bool {
        false
    }

    /// Whether the predictor is the parabola through the previous point
    /// ([`crate::continuation::arclength`]'s `curved_guess`, error `O(ds^3)`) rather than
    /// the tangent (`O(ds^2)`). Default: with [`Self::prefers_quasi_newton`]; also for a
    /// problem whose Newton converges slowly from the tangent's guess (the full model's
    /// two-parameter curves: nonlinear on the stator's radial scale `1 / kappa`).
    fn curved_predictor(&self) -> bool {
        self.prefers_quasi_newton()
    }

    /// With [`Self::prefers_quasi_newton`]: whether a step whose Broyden iterations fail is
    /// corrected again at the same step size before the step is halved, by Broyden from the
    /// Jacobian at the predictor and then, if that fails too, by Newton (for problems where
    /// a halved step costs more than a fresh Jacobian). Default: no.
    fn quasi_newton_falls_back(&self) -> bool {
        false
    }

    /// `dF/du` row-major into `ju` (`n * n`) and `dF/dp` into `jp` (`n`).
    /// Default: central differences, steps `eps^(1/3) max(|x|, 1)`.
    fn jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        central_jacobian(self, u, p, ju, jp)
    }
}

/// `prob` with its last unknown and its parameter exchanged: unknowns `[u_0.., p]`,
/// parameter the old last unknown. A two-parameter curve whose defining system has
/// `mu_o` as its last unknown and `Omega` as its parameter is solved at a fixed `mu_o`
/// this way (where the curve runs mostly in `mu_o`).
pub struct SwapLast<'a, P: ?Sized>(pub &'a P);

impl<P: ?Sized> SwapLast<'_, P> {
    /// `v` (in the swapped unknowns) and the swapped parameter `q` as the original's
    /// `(u, p)`; the same map takes `(u, p)` back to `(v, q)`.
    pub fn swap(v: &[f64], q: f64) -> (Vec<f64>, f64) {
        let mut u = v.to_vec();
        let k = u.len() - 1;
        let w = u[k];
        u[k] = q;
        (u, w)
    }
}

impl<P: ContinuationProblem + ?Sized> ContinuationProblem for SwapLast<'_, P> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn residual(&self, v: &[f64], q: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        let (u, p) = Self::swap(v, q);
        self.0.residual(&u, p, out)
    }
    fn jacobian(
        &self,
        v: &[f64],
        q: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let (u, p) = Self::swap(v, q);
        self.0.jacobian(&u, p, ju, jp)?;
        let n = self.0.dim();
        for i in 0..n {
            std::mem::swap(&mut ju[i * n + n - 1], &mut jp[i]);
        }
        Ok(())
    }
}

/// Central-difference `dF/du` and `dF/dp` of `prob` at `(u, p)`: `2 (n + 1)` residuals,
/// truncation error `O(h^2)` with `h = eps^(1/3) max(|x|, 1)`.
pub fn central_jacobian<P: ContinuationProblem + ?Sized>(
    prob: &P,
    u: &[f64],
    p: f64,
    ju: &mut [f64],
    jp: &mut [f64],
) -> Result<(), ContinuationError> {
    scaled_jacobian(prob, u, p, 1.0, ju, jp)
}

/// [`central_jacobian`] with steps `scale eps^(1/3) max(|x|, 1)` (a larger `scale` where the
/// residual itself carries rounding above `eps`, e.g. a difference Jacobian inside it).
pub fn scaled_jacobian<P: ContinuationProblem + ?Sized>(
    prob: &P,
    u: &[f64],
    p: f64,
    scale: f64,
    ju: &mut [f64],
    jp: &mut [f64],
) -> Result<(), ContinuationError> {
    let n = prob.dim();
    let step = |x: f64| scale * f64::EPSILON.cbrt() * x.abs().max(1.0);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut up = u.to_vec();
    for j in 0..n {
        let h = step(u[j]);
        up[j] = u[j] + h;
        prob.residual(&up, p, &mut fp)?;
        up[j] = u[j] - h;
        prob.residual(&up, p, &mut fm)?;
        up[j] = u[j];
        for i in 0..n {
            ju[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let h = step(p);
    prob.residual(u, p + h, &mut fp)?;
    prob.residual(u, p - h, &mut fm)?;
    for i in 0..n {
        jp[i] = (fp[i] - fm[i]) / (2.0 * h);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `F(u, p) = [u0^2 + u1^2 - p, u0 - u1^3]`: Jacobians in closed form.
    struct Circle;
    impl ContinuationProblem for Circle {
        fn dim(&self) -> usize {
            2
        }
        fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
            out[0] = u[0] * u[0] + u[1] * u[1] - p;
            out[1] = u[0] - u[1].powi(3);
            Ok(())
        }
    }

    #[test]
    fn central_jacobian_matches_closed_form() {
        let (u, p) = ([0.7, -1.3], 2.0);
        let (mut ju, mut jp) = ([0.0; 4], [0.0; 2]);
        Circle.jacobian(&u, p, &mut ju, &mut jp).unwrap();
        let exact = [2.0 * u[0], 2.0 * u[1], 1.0, -3.0 * u[1] * u[1]];
        // Central differences: truncation h^2 |F'''| / 6 with h = eps^(1/3) ~ 6e-6 and
        // |F'''| <= 6, plus rounding eps |F| / h ~ 1e-10: well below 1e-8.
        for k in 0..4 {
            assert!(
                (ju[k] - exact[k]).abs() < 1e-8,
                "ju[{k}] = {} vs {}",
                ju[k],
                exact[k]
            );
        }
        assert!((jp[0] + 1.0).abs() < 1e-8 && jp[1].abs() < 1e-8);
    }
}
