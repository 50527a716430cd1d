//! Bdf: variable-order, variable-step backward differentiation formulas (orders 1 to 5)
//! for stiff problems, in the NDF form of MATLAB's `ode15s`.
//!
//! # The method
//!
//! The history is kept as the backward differences `D_j = nabla^j y_n`, `j = 0..=k+2`, of
//! the solution on an equally spaced grid `t_n - i h` (Shampine and Reichelt, "The MATLAB
//! ODE suite", SIAM J. Sci. Comput. 18, 1997, Sec. 2; the layout of SciPy's `BDF`). A step
//! of order `k` from `t_n` to `t_{n+1} = t_n + h` predicts
//! `y_pred = sum_{j=0..=k} D_j` (the interpolating polynomial extrapolated) and solves
//!
//! ```text
//! (1 - kappa_k) gamma_k (y - y_pred) + sum_{j=1..=k} gamma_j D_j - h f(t_{n+1}, y) = 0,
//! gamma_j = sum_{i=1..=j} 1/i,
//! ```
//!
//! the numerical differentiation formula (NDF) of order `k`; with `kappa = 0` it is the BDF
//! of order `k`. The NDF coefficients `kappa = (-0.1850, -1/9, -0.0823, -0.0415, 0)` are
//! Klopfenstein's, as in `ode15s`: at orders 1-4 they lower the error constant by up to 26 %
//! at a small cost in stability angle. [`Bdf::new`] is the NDF, [`Bdf::bdf`] the plain BDF.
//!
//! **Newton.** The implicit equation is solved by a modified Newton iteration with the
//! matrix `I - c J`, `c = h / ((1 - kappa_k) gamma_k)`: at most 4 iterations, stopped when
//! the contraction rate `rho` predicts a remaining error `rho / (1 - rho) |dy| < tol_N`
//! (`tol_N = max(10 eps / rtol, min(0.03, sqrt rtol))`) and abandoned when `rho >= 1` or the
//! prediction after the iterations left exceeds `tol_N`. The Jacobian `J` is kept over many
//! steps: it is re-evaluated (at the predictor) only when the iteration fails with a
//! Jacobian from an earlier step; the LU factors of `I - c J` are kept while `h` and `k` do
//! not change. A failure with a fresh Jacobian halves `h`. A system whose Jacobian has a
//! fast-changing rank-one part `u v^T` ([`OdeSystem::jacobian_rank_one`]; the regularised
//! friction law) has that part refreshed at the predictor of every attempt, the smooth rest
//! kept from the last full Jacobian: the evaluations the system reports (two for a
//! differenced `df/dmu`, none for the full model's closed form) instead of a failed
//! iteration, `n + 2` evaluations and an LU (these evaluations are counted in
//! [`Stats::rhs_evals`], not in `jac_evals`). The iteration matrix is then
//! `I - c J = B - c u v^T` with `B = I - c J_smooth`: `B` is factored (and kept while `h`,
//! `k` and `J_smooth` do not change) and the rank-one term enters by the Sherman-Morrison
//! formula, `x = z + c (v^T z) / (1 - c v^T w) w` with `z = B^-1 b`, `w = B^-1 u` (one
//! solve per attempt for `w`, two dot products per iteration), the same solution as the
//! LU of `I - c J` up to rounding, where refactoring `I - c J` cost an LU per attempt.
//!
//! **Error and step control.** The local error of order `k` is estimated as
//! `(kappa_k gamma_k + 1/(k+1)) (y_{n+1} - y_pred)` in the RMS norm scaled by
//! `atol + rtol |y_{n+1}|`; a failure divides `h` by at most 5
//! (`factor = max(0.2, s err^(-1/(k+1)))`, safety `s = 0.9 (2 m + 1) / (2 m + n_iter)`,
//! `m = 4`, smaller the more Newton iterations the step took). After `k + 1` steps of equal
//! size the errors of orders `k - 1` and `k + 1` are estimated from `D_k` and `D_{k+2}`,
//! and the order whose step is largest is taken, the step growing by at most 10. A new
//! step size `h' = r h` re-expresses the differences on the new grid exactly
//! (`D <- (R(r) U)^T D`, the matrices of Shampine and Reichelt's variable-step NDF).
//!
//! **Start.** Order 1, with the starting step of Hairer's heuristic for order 1 (one
//! explicit Euler probe; SciPy's `select_initial_step`), unless [`Options::h0`] is set; a
//! restart ([`Stepper::restart`], a discontinuity of the right-hand side) starts again at
//! order 1 with a new Jacobian, its step no longer than the last accepted one.
//!
//! **Dense output.** On `[t_n, t_{n+1}]` the solution is the interpolating polynomial of
//! the step, of degree `k`, through `y_{n+1}, y_n, ..., y_{n+1-k}` (Newton form on the
//! backward differences), so it is as accurate as the method and passes through both ends
//! of the step: event location (the shared driver) sees the method's own accuracy.
//!
//! Tested in `tests/ode_bdf.rs`: the observed order of each fixed order 1..5 (BDF and NDF)
//! on a linear problem with fixed steps, Robertson against the published solution and
//! Van der Pol (`mu = 1e3`) against Radau5 at a tight tolerance, event times of a closed
//! form, and the rotor workload W1 against Radau5.

use super::lu;
use super::rosenbrock::Rodas;
use super::{check_state, OdeSystem, Options, SolverError, Stats, Stepper};

/// Highest order.
pub const MAX_ORDER: usize = 5;
/// Rows of the difference table: `D_0 ..= D_{k+2}` for `k = MAX_ORDER`.
const ROWS: usize = MAX_ORDER + 3;
/// Newton iterations per attempt.
const NEWTON_MAXITER: usize = 4;
/// Smallest factor of a step change after an error-test failure.
const MIN_FACTOR: f64 = 0.2;
/// Largest factor of a step increase.
const MAX_FACTOR: f64 = 10.0;
/// Klopfenstein's NDF coefficients `kappa_k`, `k = 0..=5` (`ode15s`; `kappa_5 = 0`).
const KAPPA_NDF: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// The formula's coefficients: `gamma_k`, `alpha_k = (1 - kappa_k) gamma_k` and the error
/// constants `kappa_k gamma_k + 1/(k+1)`, `k = 0..=5`.
#[derive(Clone, Copy, Debug, Default)]
struct Coefficients {
    gamma: [f64; MAX_ORDER + 1],
    alpha: [f64; MAX_ORDER + 1],
    error_const: [f64; MAX_ORDER + 1],
}

impl Coefficients {
    fn new(ndf: bool) -> Self {
        let mut c = Coefficients::default();
        for (k, &kappa_ndf) in KAPPA_NDF.iter().enumerate() {
            let kappa = if ndf { kappa_ndf } else { 0.0 };
            c.gamma[k] = (1..=k).map(|i| 1.0 / i as f64).sum();
            c.alpha[k] = (1.0 - kappa) * c.gamma[k];
            c.error_const[k] = kappa * c.gamma[k] + 1.0 / (k + 1) as f64;
        }
        c
    }
}

/// `R(order, factor)` of Shampine and Reichelt (their Eq. 2.6 with `rho = factor`):
/// `R_ij = prod_{l=1..=i} (l - 1 - factor j) / l`, `R_0j = 1`, `R_i0 = 0` (`i >= 1`).
#[allow(clippy::needless_range_loop)]
fn compute_r(order: usize, factor: f64) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    let mut r = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    r[0][..=order].fill(1.0);
    for i in 1..=order {
        for j in 1..=order {
            r[i][j] = r[i - 1][j] * ((i - 1) as f64 - factor * j as f64) / i as f64;
        }
    }
    r
}

/// `U = R(k, 1)` for every order `k` (constants of the method; [`compute_r`]'s products
/// in its order, evaluated at compile time: the same numbers).
const U_TABLES: [[[f64; MAX_ORDER + 1]; MAX_ORDER + 1]; MAX_ORDER + 1] = {
    let mut u = [[[0.0; MAX_ORDER + 1]; MAX_ORDER + 1]; MAX_ORDER + 1];
    let mut k = 0;
    while k <= MAX_ORDER {
        let mut j = 0;
        while j <= k {
            u[k][0][j] = 1.0;
            j += 1;
        }
        let mut i = 1;
        while i <= k {
            let mut j = 1;
            while j <= k {
                u[k][i][j] = u[k][i - 1][j] * ((i - 1) as f64 - 1.0 * j as f64) / i as f64;
                j += 1;
            }
            i += 1;
        }
        k += 1;
    }
    u
};

/// Re-express the differences `D_0..=D_order` (rows of `n` in `d`) for the step
/// `factor * h`: `D <- (R(factor) U)^T D`, `U = R(1)`. The interpolating polynomial is the
/// same; `D_0` is unchanged. (`U` from [`U_TABLES`]; every sum in the order of its index.)
#[allow(clippy::needless_range_loop)]
fn change_d(d: &mut [f64], n: usize, order: usize, factor: f64) {
    const M: usize = MAX_ORDER + 1;
    let r = compute_r(order, factor);
    let u = &U_TABLES[order.min(MAX_ORDER)];
    // Full 6 x 6 products (unrolled): the entries past `order` are zeros, whose products
    // add nothing.
    let mut ru = [[0.0; M]; M];
    for i in 0..M {
        for j in 0..M {
            let mut s = r[i][0] * u[0][j];
            for l in 1..M {
                s += r[i][l] * u[l][j];
            }
            ru[i][j] = s;
        }
    }
    let rows = order + 1;
    let d = &mut d[..rows * n];
    let mut old = [0.0; M];
    for c in 0..n {
        for j in 0..rows {
            old[j] = d[j * n + c];
        }
        for j in 0..rows {
            let mut s = ru[0][j] * old[0];
            for i in 1..M {
                s += ru[i][j] * old[i];
            }
            d[j * n + c] = s;
        }
    }
}

/// The variable-order BDF/NDF stepper (orders 1-5), for stiff problems.
///
/// Use it through [`Stepper`] (or the shared driver [`super::integrate`]).
#[derive(Clone, Debug)]
pub struct Bdf {
    n: usize,
    initialized: bool,
    opts: Options,
    coef: Coefficients,
    /// Fixed order and step, no error control (convergence tests): see
    /// [`Bdf::start_from_history`].
    fixed: bool,
    t: f64,
    t_prev: f64,
    /// Backward differences `D_0..D_{ROWS-1}`, rows of `n`.
    d: Vec<f64>,
    order: usize,
    /// Size of the next step (the grid spacing of `d`).
    h: f64,
    /// Size of the last accepted step.
    h_last: f64,
    /// Steps of size `h` taken since the last change of step size or order.
    n_equal_steps: usize,
    newton_tol: f64,
    jac: Vec<f64>,
    /// The system offers a rank-one part ([`OdeSystem::jacobian_rank_one`]): the Jacobian
    /// is `jac_smooth + u v^T` with `u`, `v` (`ru`, `rv`) refreshed at every attempt
    /// (`jac` then holds the last full Jacobian, unused).
    rank_one: bool,
    jac_smooth: Vec<f64>,
    ru: Vec<f64>,
    rv: Vec<f64>,
    /// `lu` holds the factors of `I - c J` (with a rank-one part: `I - c J_smooth`) for
    /// the current `c` and `J`.
    lu_valid: bool,
    /// `sm_w = B^-1 u` and `sm_denom = 1 - c v^T sm_w` are those of the current rank-one
    /// part and factors (the Sherman-Morrison solve).
    sm_valid: bool,
    sm_w: Vec<f64>,
    sm_denom: f64,
    lu: Vec<f64>,
    piv: Vec<usize>,
    /// `1 / U_ii` of the factors in `lu` (the back substitution multiplies by them).
    inv_diag: Vec<f64>,
    // Work arrays.
    y_pred: Vec<f64>,
    psi: Vec<f64>,
    y_new: Vec<f64>,
    corr: Vec<f64>,
    f: Vec<f64>,
    f_pred: Vec<f64>,
    dy: Vec<f64>,
    scale: Vec<f64>,
    inv_scale: Vec<f64>,
    /// `1 / (j h)` of the last accepted step, `j = 1..=k` (the dense output's basis).
    inv_jh: [f64; MAX_ORDER + 1],
    /// Dense output of the last accepted step: its differences `D_0..=D_k` at its end, its
    /// order and step.
    dense: Vec<f64>,
    dense_order: usize,
    stats: Stats,
}

impl Default for Bdf {
    fn default() -> Self {
        Self::with_ndf(true)
    }
}

impl Bdf {
    /// The NDF variant (Klopfenstein's coefficients, as `ode15s`); call [`Stepper::init`]
    /// before stepping.
    pub fn new() -> Self {
        Self::with_ndf(true)
    }

    /// The plain BDF (`kappa = 0`).
    #[allow(clippy::self_named_constructors)]
    pub fn bdf() -> Self {
        Self::with_ndf(false)
    }

    fn with_ndf(ndf: bool) -> Self {
        Bdf {
            n: 0,
            initialized: false,
            opts: Options::default(),
            coef: Coefficients::new(ndf),
            fixed: false,
            t: 0.0,
            t_prev: 0.0,
            d: Vec::new(),
            order: 1,
            h: 0.0,
            h_last: 0.0,
            n_equal_steps: 0,
            newton_tol: 0.0,
            jac: Vec::new(),
            rank_one: false,
            jac_smooth: Vec::new(),
            ru: Vec::new(),
            rv: Vec::new(),
            lu_valid: false,
            sm_valid: false,
            sm_w: Vec::new(),
            sm_denom: 1.0,
            lu: Vec::new(),
            piv: Vec::new(),
            inv_diag: Vec::new(),
            y_pred: Vec::new(),
            psi: Vec::new(),
            y_new: Vec::new(),
            corr: Vec::new(),
            f: Vec::new(),
            f_pred: Vec::new(),
            dy: Vec::new(),
            scale: Vec::new(),
            inv_scale: Vec::new(),
            inv_jh: [0.0; MAX_ORDER + 1],
            dense: Vec::new(),
            dense_order: 0,
            stats: Stats::default(),
        }
    }

    /// Size of the step the controller proposes next.
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// Current order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// After [`Stepper::init`]: continue with a fixed order `k = history.len() - 1` and a
    /// fixed step `h` from the solution values `history[i] = y(t - i h)`, `i = 0..=k`
    /// (exact starting values for a convergence test). No error control: every step is
    /// accepted; `Stepper::step` fails only if Newton does not converge.
    pub fn start_from_history(
        &mut self,
        t: f64,
        h: f64,
        history: &[Vec<f64>],
    ) -> Result<(), SolverError> {
        let k = history.len().saturating_sub(1);
        let h_ok = h.is_finite() && h > 0.0;
        if !(self.initialized && (1..=MAX_ORDER).contains(&k) && h_ok) {
            return Err(SolverError::InvalidInput(format!(
                "start_from_history needs init, 2 to {} values and h > 0 (got {} values, h = {h})",
                MAX_ORDER + 1,
                history.len()
            )));
        }
        let n = self.n;
        // D_j = nabla^j y_t: repeated backward differences of the values.
        let mut v: Vec<Vec<f64>> = history.to_vec();
        self.d.iter_mut().for_each(|x| *x = 0.0);
        for j in 0..=k {
            check_state(n, t, &v[0])?;
            self.d[j * n..(j + 1) * n].copy_from_slice(&v[0]);
            v = (0..v.len() - 1)
                .map(|i| (0..n).map(|c| v[i][c] - v[i + 1][c]).collect())
                .collect();
        }
        self.t = t;
        self.t_prev = t;
        self.order = k;
        self.h = h;
        self.h_last = 0.0;
        self.n_equal_steps = 0;
        self.lu_valid = false;
        self.fixed = true;
        Ok(())
    }

    /// [`Stepper::interpolate`] for `n = N`.
    #[inline(always)]
    fn interpolate_n<const N: usize>(&self, t: f64, out: &mut [f64]) {
        let out: &mut [f64; N] = (&mut out[..N]).try_into().expect("n = N");
        let d0: &[f64; N] = self.dense[..N].try_into().expect("n = N");
        *out = *d0;
        let h = self.h_last;
        if h <= 0.0 {
            return;
        }
        let mut p = 1.0;
        for j in 1..=self.dense_order {
            p *= (t - self.t + (j - 1) as f64 * h) * self.inv_jh[j];
            let row: &[f64; N] = self.dense[j * N..(j + 1) * N].try_into().expect("n = N");
            for c in 0..N {
                out[c] += p * row[c];
            }
        }
    }

    /// [`Stepper::interpolate`] for any `n`: the Newton form on the grid `t_n - i h`,
    /// `p_j = prod_{i<j} (t - t_n + i h) / ((i + 1) h)` (the reciprocals `1 / (j h)` kept
    /// from the step's acceptance).
    fn interpolate_any(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let out = &mut out[..n];
        out.copy_from_slice(&self.dense[..n]);
        let h = self.h_last;
        if h <= 0.0 {
            return;
        }
        let mut p = 1.0;
        let rows = self.dense[n..(self.dense_order + 1) * n].chunks_exact(n);
        for (j, row) in (1..).zip(rows) {
            p *= (t - self.t + (j - 1) as f64 * h) * self.inv_jh[j];
            for (o, &d) in out.iter_mut().zip(row) {
                *o += p * d;
            }
        }
    }

    /// Weighted RMS norm of `v` with the weights in `self.scale` (multiplied by their
    /// reciprocals `inv_scale`).
    fn norm(&self, v: &[f64]) -> f64 {
        if self.n == 6 {
            return self.norm_n::<6>(v);
        }
        let s: f64 = v
            .iter()
            .zip(&self.inv_scale)
            .map(|(x, s)| (x * s) * (x * s))
            .sum();
        (s / self.n as f64).sqrt()
    }

    /// [`Bdf::norm`] for `n = N`.
    #[inline(always)]
    fn norm_n<const N: usize>(&self, v: &[f64]) -> f64 {
        let v: &[f64; N] = v[..N].try_into().expect("n = N");
        let sc: &[f64; N] = self.inv_scale[..N].try_into().expect("n = N");
        let mut s = -0.0;
        for c in 0..N {
            let q = v[c] * sc[c];
            s += q * q;
        }
        (s / N as f64).sqrt()
    }

    /// The weights `atol + rtol |w_i|` of the error norm and their reciprocals (the norms,
    /// four or five per attempt, multiply by them: one division per weight and attempt
    /// instead of one per norm).
    fn set_scale(&mut self, w: &[f64]) {
        for ((s, is), wi) in self.scale.iter_mut().zip(&mut self.inv_scale).zip(w) {
            *s = self.opts.atol + self.opts.rtol * wi.abs();
            *is = 1.0 / *s;
        }
    }

    /// Order-1 starting step from `(t, y = D_0)` with `f = f(t, y)` in `self.f` (SciPy's
    /// `select_initial_step`, Hairer's heuristic): one Euler probe, one evaluation of `f`.
    #[allow(clippy::needless_range_loop)]
    fn initial_step<Sys: OdeSystem>(&mut self, sys: &Sys, span: f64) -> f64 {
        let n = self.n;
        let y0 = self.d[..n].to_vec();
        self.set_scale(&y0);
        let d0 = self.norm(&y0);
        let d1 = self.norm(&self.f.clone());
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(span);
        for i in 0..n {
            self.y_new[i] = y0[i] + h0 * self.f[i];
        }
        sys.rhs(self.t + h0, &self.y_new, &mut self.dy);
        self.stats.rhs_evals += 1;
        for i in 0..n {
            self.dy[i] -= self.f[i];
        }
        let d2 = self.norm(&self.dy.clone()) / h0;
        let h1 = if !d2.is_finite() {
            h0 * 1e-3
        } else if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).sqrt()
        };
        (100.0 * h0)
            .min(h1)
            .min(span)
            .min(self.opts.h_max)
            .max(1e3 * f64::EPSILON * self.t.abs())
    }

    /// Start at `(self.t, y = D_0)`: order 1, fresh `f` and Jacobian, starting step no
    /// larger than `h_bound`.
    fn start<Sys: OdeSystem>(
        &mut self,
        sys: &Sys,
        span: f64,
        h_bound: f64,
    ) -> Result<(), SolverError> {
        let n = self.n;
        let y0 = self.d[..n].to_vec();
        sys.rhs(self.t, &y0, &mut self.f);
        self.stats.rhs_evals += 1;
        if self.f.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t: self.t });
        }
        let f0 = std::mem::take(&mut self.f);
        let r = self.full_jacobian(sys, self.t, &y0, &f0);
        self.f = f0;
        r?;
        let h = match self.opts.h0 {
            Some(h0) => h0.min(self.opts.h_max).min(span),
            None => self.initial_step(sys, span).min(h_bound),
        };
        self.h = h;
        self.order = 1;
        self.n_equal_steps = 0;
        self.lu_valid = false;
        self.fixed = false;
        self.t_prev = self.t;
        self.h_last = 0.0;
        self.d[n..].iter_mut().for_each(|x| *x = 0.0);
        for i in 0..n {
            self.d[n + i] = h * self.f[i];
        }
        self.dense_order = 0;
        self.dense[..n].copy_from_slice(&y0);
        Ok(())
    }

    /// A full Jacobian at `(t, y)`, `f = f(t, y)`, into `jac`; with a rank-one part
    /// ([`OdeSystem::jacobian_rank_one`]) its smooth rest is kept in `jac_smooth`.
    fn full_jacobian<Sys: OdeSystem>(
        &mut self,
        sys: &Sys,
        t: f64,
        y: &[f64],
        f: &[f64],
    ) -> Result<(), SolverError> {
        self.stats.jac_evals += 1;
        self.stats.rhs_evals += sys.jacobian(t, y, f, &mut self.jac);
        if self.jac.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        self.lu_valid = false;
        self.rank_one = false;
        if let Some(e) = sys.jacobian_rank_one(t, y, &mut self.ru, &mut self.rv) {
            self.stats.rhs_evals += e;
            if self.ru.iter().chain(&self.rv).all(|v| v.is_finite()) {
                let n = self.n;
                for i in 0..n {
                    for j in 0..n {
                        self.jac_smooth[i * n + j] = self.jac[i * n + j] - self.ru[i] * self.rv[j];
                    }
                }
                self.rank_one = true;
            }
        }
        Ok(())
    }

    /// The Jacobian `jac_smooth + u v^T` with the rank-one part refreshed at the predictor
    /// `(t, y_pred)`: the steep nonlinearity's slope at this step for at most two
    /// evaluations, where a full Jacobian costs `n + 2` (on W1, where the atan's slope changes along
    /// every step, the old Jacobian failed on almost every step).
    fn refresh_rank_one<Sys: OdeSystem>(&mut self, sys: &Sys, t: f64) -> Result<(), SolverError> {
        match sys.jacobian_rank_one(t, &self.y_pred, &mut self.ru, &mut self.rv) {
            Some(e) => {
                self.stats.rhs_evals += e;
                if !self.ru.iter().chain(&self.rv).all(|v| v.is_finite()) {
                    return Err(SolverError::NonFinite { t });
                }
                // The factors of `I - c J_smooth` stay; only the correction is renewed.
                self.sm_valid = false;
            }
            None => {
                // No rank-one part here: the full Jacobian from now on.
                self.rank_one = false;
                self.lu_valid = false;
            }
        }
        Ok(())
    }

    /// With a rank-one part, `I - c J = B - c u v^T`, `B = I - c J_smooth` (factored in
    /// `lu`): `w = B^-1 u` and `1 - c v^T w` for the Sherman-Morrison solve in
    /// [`Bdf::solve`]. `false` if `I - c J` is singular (the denominator is 0).
    fn prepare_rank_one(&mut self, c: f64) -> bool {
        self.sm_w.copy_from_slice(&self.ru);
        let mut w = std::mem::take(&mut self.sm_w);
        self.lu_solve(&mut w);
        self.sm_w = w;
        let vw: f64 = self.rv.iter().zip(&self.sm_w).map(|(v, w)| v * w).sum();
        self.sm_denom = 1.0 - c * vw;
        self.sm_valid = self.sm_denom != 0.0 && self.sm_denom.is_finite();
        self.sm_valid
    }

    /// `x = B^-1 b` in place from the factors `P B = L U` in `lu`: [`lu::solve`] with the
    /// back substitution's divisions by `U_ii` replaced by products with `1 / U_ii`
    /// (`inv_diag`), which do not wait on each other (the divisions, one latency each in
    /// a chain, were a sixth of W1's process time); the result differs from the divisions'
    /// by rounding only.
    fn lu_solve(&self, b: &mut [f64]) {
        match self.n {
            // A literal size: the inlined loops are unrolled for the full model.
            6 => substitute(
                &self.lu[..36],
                &self.piv[..6],
                &self.inv_diag[..6],
                6,
                &mut b[..6],
            ),
            n => substitute(&self.lu, &self.piv, &self.inv_diag, n, b),
        }
    }

    /// `x = (I - c J)^-1 b` in place: the LU factors, and with a rank-one part the
    /// Sherman-Morrison correction `x = z + c (v^T z) / (1 - c v^T w) w`, `z = B^-1 b`.
    fn solve(&self, c: f64, b: &mut [f64]) {
        self.lu_solve(b);
        if self.rank_one {
            let vz: f64 = self.rv.iter().zip(b.iter()).map(|(v, z)| v * z).sum();
            let a = c * vz / self.sm_denom;
            for (x, &w) in b.iter_mut().zip(&self.sm_w) {
                *x += a * w;
            }
        }
    }

    /// Factor `I - c J` into `self.lu` (with a rank-one part, `I - c J_smooth`: the rest is
    /// [`Bdf::prepare_rank_one`]'s); `false` if singular.
    fn factor(&mut self, c: f64) -> bool {
        let n = self.n;
        let jac = if self.rank_one {
            &self.jac_smooth
        } else {
            &self.jac
        };
        self.sm_valid = false;
        let rows = self.lu.chunks_exact_mut(n).zip(jac.chunks_exact(n));
        for (i, (row, jrow)) in rows.enumerate() {
            for (a, &jv) in row.iter_mut().zip(jrow) {
                *a = -c * jv;
            }
            row[i] += 1.0;
        }
        self.stats.lu_decomps += 1;
        self.lu_valid = lu::factor(&mut self.lu, n, &mut self.piv);
        if self.lu_valid {
            for (i, d) in self.inv_diag.iter_mut().enumerate() {
                *d = 1.0 / self.lu[i * n + i];
            }
        }
        self.lu_valid
    }

    /// The modified Newton iteration for `y - c f(t_new, y) = y_pred - psi` from `y_pred`.
    /// Leaves the iterate in `y_new`, the total correction `y_new - y_pred` in `corr`,
    /// `f(t_new, y_pred)` in `f_pred`. Returns (converged, iterations).
    fn newton<Sys: OdeSystem>(&mut self, sys: &Sys, t_new: f64, c: f64) -> (bool, usize) {
        let n = self.n;
        self.y_new.copy_from_slice(&self.y_pred);
        self.corr.iter_mut().for_each(|x| *x = 0.0);
        let tol = self.newton_tol;
        let mut dy_norm_old: Option<f64> = None;
        let mut k = 0;
        while k < NEWTON_MAXITER {
            sys.rhs(t_new, &self.y_new, &mut self.f);
            self.stats.rhs_evals += 1;
            if k == 0 {
                self.f_pred.copy_from_slice(&self.f);
            }
            if self.f.iter().any(|v| !v.is_finite()) {
                return (false, k + 1);
            }
            for i in 0..n {
                self.dy[i] = c * self.f[i] - self.psi[i] - self.corr[i];
            }
            let mut dy = std::mem::take(&mut self.dy);
            self.solve(c, &mut dy);
            self.dy = dy;
            let dy_norm = self.norm(&self.dy);
            if !dy_norm.is_finite() {
                return (false, k + 1);
            }
            let rate = dy_norm_old.map(|old| dy_norm / old);
            if let Some(r) = rate {
                if r >= 1.0 || r.powi((NEWTON_MAXITER - k) as i32) / (1.0 - r) * dy_norm > tol {
                    return (false, k + 1);
                }
            }
            for i in 0..n {
                self.y_new[i] += self.dy[i];
                self.corr[i] += self.dy[i];
            }
            if dy_norm == 0.0 || rate.is_some_and(|r| r / (1.0 - r) * dy_norm < tol) {
                return (true, k + 1);
            }
            dy_norm_old = Some(dy_norm);
            k += 1;
        }
        (false, NEWTON_MAXITER)
    }

    /// Predictor `y_pred = sum_{j<=k} D_j` and `psi = sum_{j=1..=k} gamma_j D_j / alpha_k`.
    fn predict(&mut self) {
        match self.n {
            4 => self.predict_n::<4>(),
            6 => self.predict_n::<6>(),
            _ => self.predict_any(),
        }
    }

    /// [`Bdf::predict`] for `n = N` (unrolled: the same sums in the same order).
    #[inline(always)]
    fn predict_n<const N: usize>(&mut self) {
        let k = self.order;
        let mut yp = [0.0; N];
        let mut ps = [0.0; N];
        for j in 0..=k {
            let row: &[f64; N] = self.d[j * N..(j + 1) * N].try_into().expect("n = N");
            let g = self.coef.gamma[j];
            for c in 0..N {
                yp[c] += row[c];
                ps[c] += g * row[c];
            }
        }
        let alpha = self.coef.alpha[k];
        for c in 0..N {
            self.y_pred[c] = yp[c];
            self.psi[c] = ps[c] / alpha;
        }
    }

    fn predict_any(&mut self) {
        // Row by row (the same sums, in the same order of j, as component by component).
        let (n, k) = (self.n, self.order);
        self.y_pred.iter_mut().for_each(|x| *x = 0.0);
        self.psi.iter_mut().for_each(|x| *x = 0.0);
        for (row, &g) in self.d.chunks_exact(n).take(k + 1).zip(&self.coef.gamma) {
            for ((yp, ps), &dj) in self.y_pred.iter_mut().zip(self.psi.iter_mut()).zip(row) {
                *yp += dj;
                *ps += g * dj;
            }
        }
        let alpha = self.coef.alpha[k];
        self.psi.iter_mut().for_each(|x| *x /= alpha);
    }

    /// Accept the step to `t_new` (iterate in `y_new`, correction in `corr`): update the
    /// differences and keep the dense output.
    fn accept(&mut self, t_new: f64, h: f64) {
        match self.n {
            6 => self.update_differences_n::<6>(),
            _ => self.update_differences_any(),
        }
        let k = self.order;
        self.dense_order = k;
        self.t_prev = self.t;
        self.t = t_new;
        self.h_last = h;
        for (j, v) in self.inv_jh.iter_mut().enumerate().skip(1) {
            *v = 1.0 / (j as f64 * h);
        }
        self.h = h;
        self.n_equal_steps += 1;
        self.stats.steps += 1;
    }

    /// [`Bdf::update_differences_any`] for `n = N` (unrolled: the same operations).
    #[inline(always)]
    fn update_differences_n<const N: usize>(&mut self) {
        let k = self.order;
        let corr: [f64; N] = self.corr[..N].try_into().expect("n = N");
        // D_{k+2} = corr - D_{k+1}, D_{k+1} = corr, then D_j += D_{j+1} downwards.
        let mut next = [0.0; N];
        for c in 0..N {
            let a = self.d[(k + 1) * N + c];
            self.d[(k + 2) * N + c] = corr[c] - a;
            self.d[(k + 1) * N + c] = corr[c];
            next[c] = corr[c];
        }
        for j in (0..=k).rev() {
            for c in 0..N {
                let x = self.d[j * N + c] + next[c];
                self.d[j * N + c] = x;
                self.dense[j * N + c] = x;
                next[c] = x;
            }
        }
    }

    /// The differences of the new point: `D_{k+1}` is the correction, `D_j += D_{j+1}`
    /// downwards; the dense output keeps `D_0..=D_k`.
    fn update_differences_any(&mut self) {
        let (n, k) = (self.n, self.order);
        // D_{k+1} of the new point is the correction; D_j += D_{j+1} downwards.
        {
            let (lo, hi) = self.d.split_at_mut((k + 2) * n);
            let d_k1 = &mut lo[(k + 1) * n..];
            for ((&c, a), b) in self.corr.iter().zip(d_k1.iter_mut()).zip(&mut hi[..n]) {
                *b = c - *a;
                *a = c;
            }
        }
        for j in (0..=k).rev() {
            let (lo, hi) = self.d.split_at_mut((j + 1) * n);
            for (x, &y) in lo[j * n..].iter_mut().zip(&hi[..n]) {
                *x += y;
            }
        }
        self.dense[..(k + 1) * n].copy_from_slice(&self.d[..(k + 1) * n]);
    }

    /// After `k + 1` equal steps: the order (k - 1, k or k + 1) with the largest step, and
    /// the new step (`scale` holds the weights at the new point).
    fn change_order(&mut self, err_k: f64, safety: f64) {
        let (n, k) = (self.n, self.order);
        let norm_of = |s: &Self, row: usize, cst: f64| -> f64 {
            let mut sum = 0.0;
            for i in 0..n {
                let e = cst * s.d[row * n + i] / s.scale[i];
                sum += e * e;
            }
            (sum / n as f64).sqrt()
        };
        let err_m = if k > 1 {
            norm_of(self, k, self.coef.error_const[k - 1])
        } else {
            f64::INFINITY
        };
        let err_p = if k < MAX_ORDER {
            norm_of(self, k + 2, self.coef.error_const[k + 1])
        } else {
            f64::INFINITY
        };
        let errs = [err_m, err_k, err_p];
        let mut best = 0;
        let mut best_f = f64::NEG_INFINITY;
        for (i, e) in errs.iter().enumerate() {
            let f = e.powf(-1.0 / (k + i) as f64);
            if f > best_f {
                best_f = f;
                best = i;
            }
        }
        self.order = k + best - 1;
        let factor = (safety * best_f).min(MAX_FACTOR);
        self.h *= factor;
        change_d(&mut self.d, n, self.order, factor);
        self.n_equal_steps = 0;
        self.lu_valid = false;
    }
}

impl Stepper for Bdf {
    fn init<Sys: OdeSystem>(
        &mut self,
        sys: &Sys,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
    ) -> Result<(), SolverError> {
        Rodas::check_options(opts)?;
        let n = sys.dim();
        if n == 0 {
            return Err(SolverError::InvalidInput(
                "the system has dimension 0".to_string(),
            ));
        }
        if !(t0.is_finite() && t_end.is_finite()) || t_end <= t0 {
            return Err(SolverError::InvalidInput(format!(
                "need finite t0 < t_end (time runs forward), got {t0} and {t_end}"
            )));
        }
        self.n = n;
        check_state(n, t0, y0)?;
        if opts.rtol <= 0.0 {
            return Err(SolverError::InvalidInput(format!(
                "rtol must be > 0 for the BDF, got {}",
                opts.rtol
            )));
        }
        self.opts = opts.clone();
        self.newton_tol = (10.0 * f64::EPSILON / opts.rtol).max(0.03f64.min(opts.rtol.sqrt()));
        self.t = t0;
        self.d = vec![0.0; ROWS * n];
        self.d[..n].copy_from_slice(y0);
        self.jac = vec![0.0; n * n];
        self.jac_smooth = vec![0.0; n * n];
        self.ru = vec![0.0; n];
        self.rv = vec![0.0; n];
        self.sm_w = vec![0.0; n];
        self.sm_valid = false;
        self.lu = vec![0.0; n * n];
        self.piv = vec![0; n];
        self.inv_diag = vec![0.0; n];
        for v in [
            &mut self.y_pred,
            &mut self.psi,
            &mut self.y_new,
            &mut self.corr,
            &mut self.f,
            &mut self.f_pred,
            &mut self.dy,
            &mut self.scale,
            &mut self.inv_scale,
        ] {
            *v = vec![0.0; n];
        }
        self.dense = vec![0.0; (MAX_ORDER + 1) * n];
        self.stats = Stats::default();
        self.initialized = true;
        self.start(sys, t_end - t0, f64::INFINITY)
    }

    fn step<Sys: OdeSystem>(&mut self, sys: &Sys, t_stop: f64) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Bdf::step called before init".to_string(),
            ));
        }
        let t = self.t;
        if !t_stop.is_finite() || t_stop <= t {
            return Err(SolverError::InvalidInput(format!(
                "t_stop = {t_stop} must be finite and beyond t = {t}"
            )));
        }
        let n = self.n;
        let min_step = 10.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE);
        let mut h = self.h;
        if h > self.opts.h_max {
            change_d(&mut self.d, n, self.order, self.opts.h_max / h);
            h = self.opts.h_max;
            self.n_equal_steps = 0;
            self.lu_valid = false;
        } else if h < min_step {
            change_d(&mut self.d, n, self.order, min_step / h);
            h = min_step;
            self.n_equal_steps = 0;
            self.lu_valid = false;
        }
        // The Jacobian was evaluated on this step (a Newton failure with it halves h).
        loop {
            // The Jacobian was evaluated for this attempt. Per attempt, not per step (as in
            // SciPy): after a halving the Jacobian from the larger attempt is refreshed at
            // the new predictor before halving again. On W1, where the atan's slope changes
            // along every step, per step meant 4 times the steps.
            let mut jac_current = false;
            if h < min_step || !h.is_finite() {
                return Err(SolverError::StepSizeUnderflow { t, h });
            }
            if self.stats.steps + self.stats.rejected >= self.opts.max_steps {
                return Err(SolverError::MaxSteps {
                    t,
                    max_steps: self.opts.max_steps,
                });
            }
            let mut t_new = t + h;
            if t + 1.0001 * h >= t_stop {
                t_new = t_stop;
                let factor = (t_new - t) / h;
                if factor != 1.0 {
                    change_d(&mut self.d, n, self.order, factor);
                    self.n_equal_steps = 0;
                    self.lu_valid = false;
                }
            }
            h = t_new - t;
            self.h = h;
            self.predict();
            let y_pred = std::mem::take(&mut self.y_pred);
            self.set_scale(&y_pred);
            self.y_pred = y_pred;
            if self.rank_one {
                self.refresh_rank_one(sys, t_new)?;
            }
            let c = h / self.coef.alpha[self.order];
            let (converged, n_iter) = loop {
                // The factors are renewed whenever h or k change: on a stiff problem an
                // iteration matrix for another h contracts too slowly (SciPy keeps it over
                // error-test failures; on W1 that doubles the steps).
                if !self.lu_valid && !self.factor(c) {
                    break (false, 0);
                }
                if self.rank_one && !self.sm_valid && !self.prepare_rank_one(c) {
                    break (false, 0);
                }
                let r = self.newton(sys, t_new, c);
                if r.0 || jac_current || self.f_pred.iter().any(|v| !v.is_finite()) {
                    break r;
                }
                // Failed with an old Jacobian: a new one at the predictor, then again.
                let (yp, fp) = (
                    std::mem::take(&mut self.y_pred),
                    std::mem::take(&mut self.f_pred),
                );
                let r = self.full_jacobian(sys, t_new, &yp, &fp);
                (self.y_pred, self.f_pred) = (yp, fp);
                r?;
                jac_current = true;
                self.lu_valid = false;
            };
            if !converged {
                if self.fixed {
                    return Err(SolverError::StepSizeUnderflow { t, h });
                }
                self.stats.rejected += 1;
                h *= 0.5;
                change_d(&mut self.d, n, self.order, 0.5);
                self.n_equal_steps = 0;
                self.lu_valid = false;
                continue;
            }
            let safety =
                0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + n_iter) as f64;
            let y_new = std::mem::take(&mut self.y_new);
            self.set_scale(&y_new);
            self.y_new = y_new;
            let ec = self.coef.error_const[self.order];
            let err = ec * self.norm(&self.corr);
            if err > 1.0 && !self.fixed {
                let factor = MIN_FACTOR.max(safety * err.powf(-1.0 / (self.order + 1) as f64));
                self.stats.rejected += 1;
                h *= factor;
                change_d(&mut self.d, n, self.order, factor);
                self.n_equal_steps = 0;
                self.lu_valid = false;
                continue;
            }
            self.accept(t_new, h);
            if !self.fixed && self.n_equal_steps > self.order {
                self.change_order(err, safety);
            }
            return Ok(());
        }
    }

    fn restart<Sys: OdeSystem>(&mut self, sys: &Sys, t: f64, y: &[f64]) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Bdf::restart called before init".to_string(),
            ));
        }
        check_state(self.n, t, y)?;
        let h_bound = if self.h_last > 0.0 {
            self.h_last
        } else {
            f64::INFINITY
        };
        self.t = t;
        self.d[..self.n].copy_from_slice(y);
        self.start(sys, f64::INFINITY, h_bound)
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn y(&self) -> &[f64] {
        &self.d[..self.n]
    }

    fn interpolate(&self, t: f64, out: &mut [f64]) {
        // The models' sizes with `n` a constant (unrolled, no bounds checks, no library
        // copy): the same operations in the same order as `interpolate_any`.
        match self.n {
            4 => self.interpolate_n::<4>(t, out),
            6 => self.interpolate_n::<6>(t, out),
            _ => self.interpolate_any(t, out),
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

/// Forward and back substitution with the row-pivoted LU factors `a` (`n x n`, row-major,
/// the unit lower triangle below the diagonal) and the diagonal's reciprocals `inv_diag`:
/// `b` becomes the solution, in place. Inlined, so that a literal `n` unrolls the loops.
#[inline(always)]
fn substitute(a: &[f64], piv: &[usize], inv_diag: &[f64], n: usize, b: &mut [f64]) {
    let (a, b) = (&a[..n * n], &mut b[..n]);
    for k in 0..n {
        b.swap(k, piv[k].min(n - 1));
    }
    for i in 1..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s * inv_diag[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn change_d_keeps_the_polynomial() {
        // Differences of p(t) = 1 + 2 t - t^2 + 0.5 t^3 on the grid 0, -h, -2h, -3h; after
        // change_d(r) they must be those of p on the grid 0, -r h, ... (cubic: exact).
        let p = |t: f64| 1.0 + 2.0 * t - t * t + 0.5 * t * t * t;
        let diffs = |h: f64| {
            let mut v: Vec<f64> = (0..4).map(|i| p(-(i as f64) * h)).collect();
            let mut d = Vec::new();
            for _ in 0..4 {
                d.push(v[0]);
                v = v.windows(2).map(|w| w[0] - w[1]).collect();
            }
            d
        };
        let (h, r) = (0.3, 0.37);
        let mut d = diffs(h);
        change_d(&mut d, 1, 3, r);
        let want = diffs(r * h);
        for (a, b) in d.iter().zip(&want) {
            // Round-off of a 4 x 4 product of O(1) entries.
            assert!((a - b).abs() < 1e-13, "{d:?} vs {want:?}");
        }
    }
}
