//! A Taylor series method of high order for systems that provide the Taylor coefficients of
//! their solution ([`OdeSystem::taylor_coefficients`], by automatic differentiation
//! recurrences in the system itself).
//!
//! Each step expands the solution through `(t, y)` to order `p`,
//! `y(t + h) = sum_{k=0..p} c_k h^k` (`c_k = y^(k)(t) / k!`), and evaluates the polynomial
//! at the step's end. The step is chosen a priori from the last two coefficients (Jorba and
//! Zou, *A software package for the numerical integration of ODEs by means of high-order
//! Taylor methods*, Exp. Math. 14, 2005, section 3.2), per component `i` with the scale
//! `tol_i = atol + rtol |y_i|`:
//!
//! `h = safety * min_i min( (tol_i / |c_{p-1,i}|)^(1/(p-1)), (tol_i / |c_{p,i}|)^(1/p) )`,
//!
//! so that the last two terms of the series are below the tolerance and the first omitted
//! one (`~ c_p h^p (h / rho)`, `rho` the radius of convergence) smaller still. There is no
//! rejected step. The step needs no history, so a restart (a mode switch of the exact
//! friction) costs nothing and the first step after it is the one the new mode's own
//! coefficients allow.
//!
//! Dense output is the series itself: [`Stepper::interpolate`] evaluates the step's
//! polynomial (of order `p`, the same one the step's end comes from). The shared driver
//! locates events on it as for every method, with [`TAYLOR_EVENT_SUBSTEPS`] samples per
//! step instead of 4, since a step may span a larger part of the event functions'
//! oscillation (see [`Stepper::event_substeps`]).
//!
//! Work: [`Stats::rhs_evals`] counts one per order of each expansion (each order is one pass
//! through the system's operations, as one evaluation of `f` is; the passes grow linearly
//! in the order, so an expansion of order `p` costs about `p^2 / 2` such operations on
//! scalars).

use super::{check_state, OdeSystem, Options, SolverError, Stats, Stepper};

/// Highest order a [`Taylor`] stepper accepts.
pub const MAX_ORDER: usize = 40;

/// Lowest order a [`Taylor`] stepper accepts.
pub const MIN_ORDER: usize = 2;

/// The order of [`crate::ode::Method::Taylor`] where none is given (`jeffcott simulate
/// --method taylor`), chosen by measurement on workload W2 at rtol 1e-8 (README, "The
/// Taylor method on the rigid model's segments"): 2.51 steps per mode switch (order 20:
/// 3.50, 22: 3.00; higher orders stay at 2.5, a segment's steps being at least its length
/// over the step, rounded up) with a tenth of DOP853's error. Jorba and Zou's order for
/// the least work on smooth solutions, `-ln(tol) / 2 + 1` (11 at 1e-8), takes 7.5 steps per
/// switch there: the segments are too short for the cheaper, shorter steps.
pub const DEFAULT_ORDER: usize = 24;

/// Event samples per step of the Taylor method (the other methods take
/// 4, the default of [`Stepper::event_substeps`]).
pub const TAYLOR_EVENT_SUBSTEPS: usize = 8;

/// Coefficient `k` of the product of two series `a b`, given their coefficients `0..=k`.
#[inline]
pub fn mul(a: &[f64], b: &[f64], k: usize) -> f64 {
    a[..=k]
        .iter()
        .zip(b[..=k].iter().rev())
        .map(|(x, y)| x * y)
        .sum()
}

/// Coefficient `k` of the two products `a b` and `a c` in one pass.
#[inline]
pub fn mul2(a: &[f64], b: &[f64], c: &[f64], k: usize) -> (f64, f64) {
    let (mut x, mut y) = (0.0, 0.0);
    for ((a, b), c) in a[..=k]
        .iter()
        .zip(b[..=k].iter().rev())
        .zip(c[..=k].iter().rev())
    {
        x += a * b;
        y += a * c;
    }
    (x, y)
}

/// Coefficient `k` of the quotient `q = num / den`, given `num_k`, `den`'s coefficients
/// `0..=k` and `q`'s `0..k`: `q_k = (num_k - sum_{j=1..k} den_j q_{k-j}) / den_0`.
#[inline]
pub fn div(num_k: f64, den: &[f64], q: &[f64], k: usize) -> f64 {
    let s: f64 = den[1..=k]
        .iter()
        .zip(q[..k].iter().rev())
        .map(|(d, q)| d * q)
        .sum();
    (num_k - s) / den[0]
}

/// Coefficient `k` of `sin x` and `cos x` given `x`'s coefficients `0..=k` and theirs
/// `0..k`: `s_k = (1/k) sum_{j=1..k} j x_j c_{k-j}`, `c_k = -(1/k) sum j x_j s_{k-j}`.
#[inline]
pub fn sin_cos(x: &[f64], s: &[f64], c: &[f64], k: usize) -> (f64, f64) {
    if k == 0 {
        return x[0].sin_cos();
    }
    let (mut a, mut b) = (0.0, 0.0);
    for (j, ((x, c), s)) in x[1..=k]
        .iter()
        .zip(c[..k].iter().rev())
        .zip(s[..k].iter().rev())
        .enumerate()
    {
        let jx = (j + 1) as f64 * x;
        a += jx * c;
        b += jx * s;
    }
    (a / k as f64, -b / k as f64)
}

/// The Taylor series method of a fixed order (module doc).
#[derive(Clone, Debug)]
pub struct Taylor {
    order: usize,
    safety: f64,
    n: usize,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    /// The last step's expansion at `t_prev`: `coef[k * n + i]`.
    coef: Vec<f64>,
    /// The same by component, for the dense output: `poly[i * (order + 1) + k]`.
    poly: Vec<f64>,
    h: f64,
    rtol: f64,
    atol: f64,
    h_max: f64,
    stats: Stats,
    initialized: bool,
}

impl Taylor {
    /// A stepper of order `order` (`2..=`[`MAX_ORDER`]; [`Stepper::init`] refuses others)
    /// with the safety factor `exp(-0.7 / (order - 1))` of Jorba and Zou.
    pub fn new(order: usize) -> Self {
        Taylor {
            order,
            safety: (-0.7 / (order.max(2) as f64 - 1.0)).exp(),
            n: 0,
            t: 0.0,
            t_prev: 0.0,
            y: Vec::new(),
            coef: Vec::new(),
            poly: Vec::new(),
            h: f64::NAN,
            rtol: 0.0,
            atol: 0.0,
            h_max: f64::INFINITY,
            stats: Stats::default(),
            initialized: false,
        }
    }

    /// The order of the expansions.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The last step taken (NaN before the first).
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// The step the last two coefficients of the expansion in `coef` allow at `y`.
    fn step_size(&self) -> f64 {
        let (n, p) = (self.n, self.order);
        let mut h = f64::INFINITY;
        for i in 0..n {
            let tol = self.atol + self.rtol * self.y[i].abs();
            for k in [p - 1, p] {
                let a = self.coef[k * n + i].abs();
                if a > 0.0 {
                    h = h.min((tol / a).powf(1.0 / k as f64));
                }
            }
        }
        self.safety * h
    }

    fn constant_dense(&mut self) {
        let n = self.n;
        self.coef.iter_mut().for_each(|c| *c = 0.0);
        self.coef[..n].copy_from_slice(&self.y);
        self.transpose();
    }

    /// `poly` from `coef`.
    fn transpose(&mut self) {
        let (n, l) = (self.n, self.order + 1);
        for (k, row) in self.coef.chunks_exact(n).enumerate() {
            for (i, c) in row.iter().enumerate() {
                self.poly[i * l + k] = *c;
            }
        }
    }
}

impl Stepper for Taylor {
    fn init<S: OdeSystem>(
        &mut self,
        sys: &S,
        t0: f64,
        y0: &[f64],
        _t_end: f64,
        opts: &Options,
    ) -> Result<(), SolverError> {
        let n = sys.dim();
        check_state(n, t0, y0)?;
        if !(MIN_ORDER..=MAX_ORDER).contains(&self.order) {
            return Err(SolverError::InvalidInput(format!(
                "the Taylor method's order must be in {MIN_ORDER}..={MAX_ORDER}, got {}",
                self.order
            )));
        }
        if !(opts.rtol >= 0.0 && opts.atol >= 0.0 && opts.rtol + opts.atol > 0.0) {
            return Err(SolverError::InvalidInput(format!(
                "tolerances must be >= 0 and not both 0, got rtol = {}, atol = {}",
                opts.rtol, opts.atol
            )));
        }
        if !(opts.h_max > 0.0) {
            return Err(SolverError::InvalidInput(format!(
                "h_max must be > 0, got {}",
                opts.h_max
            )));
        }
        self.n = n;
        self.t = t0;
        self.t_prev = t0;
        self.y = y0.to_vec();
        self.coef = vec![0.0; (self.order + 1) * n];
        self.poly = vec![0.0; (self.order + 1) * n];
        self.rtol = opts.rtol;
        self.atol = opts.atol;
        self.h_max = opts.h_max;
        self.stats = Stats::default();
        // A probe of order 2 (the steps expand again at their own start).
        let mut probe = vec![0.0; 3 * n];
        if !sys.taylor_coefficients(t0, y0, 2, &mut probe) {
            return Err(SolverError::InvalidInput(
                "the Taylor method needs a system that provides the Taylor coefficients of its \
                 solution (OdeSystem::taylor_coefficients)"
                    .into(),
            ));
        }
        self.constant_dense();
        self.initialized = true;
        Ok(())
    }

    fn step<S: OdeSystem>(&mut self, sys: &S, t_stop: f64) -> Result<(), SolverError> {
        let p = self.order;
        if !sys.taylor_coefficients(self.t, &self.y, p, &mut self.coef) {
            return Err(SolverError::InvalidInput(
                "the system provides no Taylor coefficients".into(),
            ));
        }
        self.stats.rhs_evals += p as u64;
        if self.coef.iter().any(|c| !c.is_finite()) {
            return Err(SolverError::NonFinite { t: self.t });
        }
        let mut h = self.step_size().min(self.h_max);
        let last = h >= t_stop - self.t;
        if last {
            h = t_stop - self.t;
        }
        if !(h > 4.0 * f64::EPSILON * self.t.abs().max(1.0)) && !last {
            return Err(SolverError::StepSizeUnderflow { t: self.t, h });
        }
        let t_new = if last { t_stop } else { self.t + h };
        let hs = t_new - self.t;
        self.t_prev = self.t;
        self.transpose();
        let mut y = std::mem::take(&mut self.y);
        self.interpolate(t_new, &mut y);
        self.y = y;
        self.t = t_new;
        self.h = hs;
        self.stats.steps += 1;
        Ok(())
    }

    fn restart<S: OdeSystem>(&mut self, _sys: &S, t: f64, y: &[f64]) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Taylor::restart called before init".into(),
            ));
        }
        check_state(self.n, t, y)?;
        self.t = t;
        self.t_prev = t;
        self.y.copy_from_slice(y);
        self.constant_dense();
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn interpolate(&self, t: f64, out: &mut [f64]) {
        let dt = t - self.t_prev;
        for (o, c) in out.iter_mut().zip(self.poly.chunks_exact(self.order + 1)) {
            *o = c.iter().rev().fold(0.0, |v, c| v * dt + c);
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn event_substeps(&self) -> usize {
        TAYLOR_EVENT_SUBSTEPS
    }
}
