//! Radau5: the 3-stage Radau IIA collocation method of order 5 for stiff problems.
//!
//! # The method
//!
//! [`Radau5`] follows E. Hairer and G. Wanner's RADAU5 (`radau5.f`; Solving ODEs II,
//! Sec. IV.8): the implicit Runge-Kutta method whose stages are the collocation
//! conditions at the Radau points `c = ((4 - sqrt 6)/10, (4 + sqrt 6)/10, 1)`. It is
//! L-stable and stiffly accurate, of order 5 (stage order 3). The stage increments
//! `Z = (z_1, z_2, z_3)`, `z_i ~ y(t + c_i h) - y(t)`, solve
//!
//! ```text
//! Z = h (A (x) I) F(Z),   F(Z)_i = f(t + c_i h, y + z_i),   y1 = y + z_3,
//! ```
//!
//! by a simplified Newton iteration with the Jacobian `J` at the start of a step (or an
//! older one, see below). The iteration is written in the variables `W = (T^-1 (x) I) Z`
//! that diagonalise `A^-1` into one real eigenvalue `gamma = u1^-1 ~ 3.6378` and a complex
//! pair `alpha +- i beta ~ 2.6811 +- 3.0504 i`, so every iteration solves one real `n x n`
//! system with `E1 = (gamma/h) I - J` and one complex `n x n` system with
//! `E2 = ((alpha + i beta)/h) I - J` (here as the equivalent real `2n x 2n` system
//! `[[alpha/h I - J, -beta/h I], [beta/h I, alpha/h I - J]]`). One Jacobian and one pair of
//! LU decompositions serve all iterations of a step; [`Stats::lu_decomps`] counts pairs
//! (radau5.f's `NDEC`).
//!
//! # Source of the constants
//!
//! The nodes, `u1`, `alph`, `beta`, the transformation matrices `T`, `T^-1` and the error
//! coefficients `dd1..dd3` are those of radau5.f (subroutine `RADCOR`, copied digit for
//! digit; `u1, alph, beta` are computed there from cube roots exactly as below). The
//! unit tests check `T^-1 T = I` and that `T^-1 A^-1 T` is the block diagonal
//! `[[gamma, 0, 0], [0, alpha, -beta], [0, beta, alpha]]` for the Radau IIA matrix `A`.
//!
//! # Newton iteration, Jacobian reuse
//!
//! As in radau5.f: at most `NIT = 7` iterations; starting values from the collocation
//! polynomial of the last accepted step (zero on the first step); stop when
//! `faccon * |dW| <= fnewt` with `fnewt = max(10 eps / rtol', min(0.03, rtol'^0.5))`;
//! convergence rate `theta` estimated from successive increments. A rate `theta >= 0.99`
//! (divergence) or `NIT` iterations halve the step; a rate too slow to reach `fnewt`
//! within `NIT` iterations shrinks it by radau5.f's `hhfac`. Both count as rejected steps
//! (also reported separately by [`Radau5::newton_failures`]). After a failure the
//! Jacobian is recomputed unless it is already the one at the current point. After an
//! accepted step the Jacobian is kept if the iteration converged fast
//! (`theta <= 0.001`), and then also the LU decompositions if the new step size is within a
//! factor `[1, 1.2]` of the old one (the step is then kept unchanged).
//!
//! # Error estimate and step-size control
//!
//! Hairer's estimate (Solving ODEs II, Sec. IV.8, (8.19)-(8.20)):
//! `err = (I - h gamma0 J)^-1 [gamma0 h f(t, y) + e1 z1 + e2 z2 + e3 z3]`, computed as
//! `E1^-1 (f(t, y) + (dd1 z1 + dd2 z2 + dd3 z3)/h)`, in the RMS norm scaled by
//! `atol' + rtol' |y|` at the start of the step. On the first step and after a rejection,
//! if `err >= 1`, it is filtered once more: `E1^-1 (f(t, y + err) + (dd . z)/h)`.
//! The estimate is `O(h^4)`: the tolerances are transformed as radau5.f does,
//! `rtol' = 0.1 rtol^(2/3)`, `atol' = rtol' atol / rtol` (with `rtol = 0`,
//! `atol' = 0.1 atol^(2/3)`), so that the global error roughly follows the requested
//! tolerance. New step `h / quot` with `quot = clamp(err^(1/4) / fac, 1/8, 5)`,
//! `fac = min(0.9, 0.9 (1 + 2 NIT) / (newt + 2 NIT))`, combined with Gustafsson's
//! predictive controller after the first accepted step; after a rejection the next step may
//! not grow, and a rejection of the very first step divides `h` by 10. A singular matrix
//! halves the step (five consecutive times: [`SolverError::SingularMatrix`]); a
//! non-finite right-hand side or state during the iteration divides it by 5 (20
//! consecutive times: [`SolverError::NonFinite`]). A step driven below what `t` can resolve
//! (e.g. by repeated Newton failure) is [`SolverError::StepSizeUnderflow`].
//!
//! Without `Options::h0` the first step comes from Hairer's starting-step heuristic (as in
//! [`super::rosenbrock::Rodas`]; radau5.f itself starts with `1e-6`).
//!
//! # Dense output
//!
//! The collocation polynomial of the last step (order 3, exact at both ends), radau5.f's
//! `CONTR5`: with `s = (t - t1)/h` in `[-1, 0]`,
//! `y(s) = y1 + s (K1 + (s - c2 + 1) (K2 + (s - c1 + 1) K3))`.
//!
//! # Deviations from radau5.f
//!
//! * The Newton iteration is accepted as converged only after two iterations (its rate
//!   measured), not after one on the strength of the last step's rate as radau5.f does
//!   ([`Radau5::with_min_newton_iterations`] restores that). On regularised friction in
//!   stick, one iteration with a reused Jacobian was accepted with a velocity error larger
//!   than the width of the `atan`'s linear region: on the belt model (`delta_f = 1e8`,
//!   `rtol 1e-8`) the result was off by 2e-6 with radau5.f's rule and by 1.4e-10 with
//!   ours, at fewer steps; on W1 over `[0, 5]` the error was 5e-5 against 1.2e-5.
//! * Starting step from Hairer's heuristic (radau5.f: `1e-6`), floored at `1e3` ulps of `t`.
//!
//! # Known weaknesses (measured)
//!
//! * Hairer's estimate is filtered by `(I - h gamma0 J)^-1` and sees little of the error
//!   of purely stiff components: on `y' = -1e6 (y - cos t) - sin t` the steps grow to ~5
//!   and the error is 50-1000 times `rtol` (on non-stiff problems it is ~30 times below).
//! * The order-3 dense output with such long steps: 2.4e-4 interpolation error in that
//!   example (events located accordingly); bound `Options::h_max` when events matter.
//! * At loose tolerances (`rtol 1e-6` on the belt model with `delta_f = 1e8`) the Newton
//!   tolerance exceeds the width of the friction law's linear region (1e-8 in velocity),
//!   the simplified Newton iteration fails over and over, and the run takes millions of
//!   steps. Rodas (no Newton iteration) has no such problem.
//!
//! # Measurements on workload W1
//!
//! The 6-state rotor model with regularised Coulomb friction (`delta_f = 1e8`) in
//! pure-stick backward whirl, `y0 = (1.001, 0, 0, 0, -20, 0)`, `tau in [0, 200]`,
//! `rtol 1e-8`, `atol 1e-10`, release build (`examples/compare_w1.rs`). "error": max-norm
//! difference of the state at `tau = 200` from Radau5 at `rtol 1e-11`, `atol 1e-13`
//! (4.0M steps, 77 s; over `[0, 5]` that reference and Rodas5P at `rtol 1e-11` agree to
//! 1e-6). Wall times were taken with the two cores shared with other jobs (Rodas5P alone
//! took 24 s before): compare them with each other, and with care.
//!
//! ```text
//! method                     steps   rejected  rhs evals  LU (pairs)  wall    error
//! Radau5                     2.90M   4.28M(*)  69.4M      7.18M       54 s    1.9e-5
//! Rodas5P                    10.24M  0.69M     178.9M     21.2M       64 s    4.6e-4
//! diff.-equations BDF (h0 1e-6) 174k 0         0.80M      -           0.84 s  2.0e-4
//! (*) 4.28M of them Newton failures, 100 error-test rejections.
//! span [0, 5]: Radau5 81k steps / 121k rejected / 0.66 s / error 1.2e-5;
//!              radau5.f's 1-iteration rule 52k / 68k / 0.31 s / 5e-5;
//!              Rodas5P 243k / 21k / 0.81 s / 3.4e-4.
//! ```
//!
//! Radau5 takes 3.5 times fewer steps than Rodas5P and is 25 times more accurate, but its
//! step is limited by Newton failures (1.5 per accepted step: the extrapolated starting
//! values and the frozen Jacobian leave the friction law's linear region), so the cost is
//! of the same order as Rodas5P's; both are ~60 times slower than the BDF on this workload.

use super::lu;
use super::{check_state, OdeSystem, Options, SolverError, Stats, Stepper};

/// Constants of radau5.f (`RADCOR`), with all of its digits.
#[allow(clippy::excessive_precision)]
mod coef {
    /// `sqrt(6)`.
    fn sq6() -> f64 {
        6f64.sqrt()
    }
    /// First node `(4 - sqrt 6)/10`.
    pub(super) fn c1() -> f64 {
        (4.0 - sq6()) / 10.0
    }
    /// Second node `(4 + sqrt 6)/10`.
    pub(super) fn c2() -> f64 {
        (4.0 + sq6()) / 10.0
    }
    /// Error-estimate coefficients `dd1, dd2, dd3`.
    pub(super) fn dd() -> [f64; 3] {
        [
            -(13.0 + 7.0 * sq6()) / 3.0,
            (-13.0 + 7.0 * sq6()) / 3.0,
            -1.0 / 3.0,
        ]
    }
    /// `(u1, alph, beta)` after radau5.f's normalisation: `u1` is the real eigenvalue of
    /// `A^-1`, `alph +- i beta` the complex pair.
    pub(super) fn eig() -> (f64, f64, f64) {
        let c81 = 81f64.powf(1.0 / 3.0);
        let c9 = 9f64.powf(1.0 / 3.0);
        let u1 = (6.0 + c81 - c9) / 30.0;
        let alph = (12.0 - c81 + c9) / 60.0;
        let beta = (c81 + c9) * 3f64.sqrt() / 60.0;
        let cno = alph * alph + beta * beta;
        (1.0 / u1, alph / cno, beta / cno)
    }
    /// Transformation `T` (`T32 = 1`, `T33 = 0`).
    pub(super) const T: [[f64; 3]; 3] = [
        [
            9.1232394870892942792e-02,
            -0.14125529502095420843,
            -3.0029194105147424492e-02,
        ],
        [
            0.24171793270710701896,
            0.20412935229379993199,
            0.38294211275726193779,
        ],
        [0.96604818261509293619, 1.0, 0.0],
    ];
    /// Its inverse `T^-1`.
    pub(super) const TI: [[f64; 3]; 3] = [
        [
            4.3255798900631553510,
            0.33919925181580986954,
            0.54177053993587487119,
        ],
        [
            -4.1787185915519047273,
            -0.32768282076106238708,
            0.47662355450055045196,
        ],
        [
            -0.50287263494578687595,
            2.5719269498556054292,
            -0.59603920482822492497,
        ],
    ];
}

/// Safety factor of the step-size controller.
const SAFE: f64 = 0.9;
/// Largest number of Newton iterations.
const NIT: u32 = 7;
/// Convergence rate below which the Jacobian is kept for the next step.
const THET: f64 = 0.001;
/// The step (and the LU decompositions) stay unchanged if `h_new / h` is in this range.
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
/// Bounds of `quot = h / h_new`: the step shrinks by at most 5 and grows by at most 8.
const FACL: f64 = 5.0;
const FACR: f64 = 1.0 / 8.0;
/// Consecutive singular iteration matrices (each halving `h`) before giving up.
const MAX_SINGULAR: u32 = 5;
/// Consecutive non-finite trial steps (each dividing `h` by 5) before giving up.
const MAX_NON_FINITE: u32 = 20;

/// How a Newton iteration ended.
enum Newton {
    /// Converged after this many iterations.
    Converged(u32),
    /// Converging too slowly: retry with the step multiplied by this factor.
    Slow(f64),
    /// Diverging or too many iterations: halve the step.
    Failed,
    /// A stage value or derivative was not finite.
    NonFinite,
}

/// The Radau IIA (order 5) stepper: stiff, L-stable, dense output of order 3.
///
/// Use it through [`Stepper`] (or the shared driver [`super::integrate`]).
#[derive(Clone, Debug, Default)]
pub struct Radau5 {
    n: usize,
    initialized: bool,
    /// Fixed-step mode (tests of the convergence order): no error control.
    fixed: bool,
    opts: Options,
    /// Transformed tolerances (radau5.f) and Newton stopping tolerance.
    rtol: f64,
    atol: f64,
    fnewt: f64,
    // Constants.
    c: [f64; 3],
    dd: [f64; 3],
    u1: f64,
    alph: f64,
    beta: f64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    /// Proposed size of the next step.
    h: f64,
    /// Size of the last accepted step (`HOLD`; 0 before the first).
    h_old: f64,
    /// No step accepted since init or restart.
    first: bool,
    /// The last trial was rejected.
    reject: bool,
    n_accepted: u64,
    /// Step and error of the last accepted step (Gustafsson's controller).
    h_acc: f64,
    err_acc: f64,
    /// Newton state carried over steps.
    faccon: f64,
    theta: f64,
    /// `f(t, y)`.
    f0: Vec<f64>,
    jac: Vec<f64>,
    /// `jac` is the Jacobian at the current `(t, y)` (radau5.f's `CALJAC`).
    jac_current: bool,
    /// A new Jacobian is needed before the next trial.
    need_jac: bool,
    /// Step size for which `e1` and `e2` hold the decompositions (`NaN`: none).
    lu_h: f64,
    e1: Vec<f64>,
    piv1: Vec<usize>,
    /// Real form of the complex matrix, `2n x 2n`.
    e2: Vec<f64>,
    piv2: Vec<usize>,
    /// Stage increments `z_1, z_2, z_3` (3 blocks of `n`), physical variables.
    z: Vec<f64>,
    /// The same in transformed variables `W = T^-1 Z` (`F1, F2, F3` of radau5.f).
    w: Vec<f64>,
    /// Stage derivatives, then Newton increments (3 blocks of `n`).
    fz: Vec<f64>,
    /// Dense-output coefficients `K1, K2, K3` of the last accepted step (3 blocks).
    cont: Vec<f64>,
    /// Error scale `atol' + rtol' |y|`.
    scal: Vec<f64>,
    tmp: Vec<f64>,
    tmp2: Vec<f64>,
    tmp3: Vec<f64>,
    stats: Stats,
    newton_failures: u64,
    /// Fewest Newton iterations accepted as converged.
    min_newton: u32,
}

impl Radau5 {
    /// A new stepper; call [`Stepper::init`] before stepping.
    pub fn new() -> Self {
        Self::default()
    }

    /// A stepper that takes constant steps `Options::h0` (which it then requires) without
    /// error control, for convergence tests: every step is accepted once the Newton
    /// iteration (to the tolerances of the options, up to 28 iterations) has converged. A
    /// diverging Newton iteration still halves the step.
    pub fn fixed_step() -> Self {
        Radau5 {
            fixed: true,
            ..Self::default()
        }
    }

    /// Accept a Newton iteration as converged after `k >= 1` iterations at the earliest
    /// (default 2; 1 is radau5.f's rule).
    pub fn with_min_newton_iterations(mut self, k: u32) -> Self {
        self.min_newton = k.max(1);
        self
    }

    /// Size of the step the controller proposes next.
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// Failed Newton iterations so far (included in [`Stats::rejected`]).
    pub fn newton_failures(&self) -> u64 {
        self.newton_failures
    }

    fn check_options(&self, opts: &Options) -> Result<(), SolverError> {
        let bad = |s: String| Err(SolverError::InvalidInput(s));
        if !(opts.rtol.is_finite() && opts.rtol >= 0.0) {
            return bad(format!("rtol must be finite and >= 0, got {}", opts.rtol));
        }
        if !(opts.atol.is_finite() && opts.atol > 0.0) {
            return bad(format!("atol must be finite and > 0, got {}", opts.atol));
        }
        if let Some(h0) = opts.h0 {
            if !(h0.is_finite() && h0 > 0.0) {
                return bad(format!("h0 must be finite and > 0, got {h0}"));
            }
        } else if self.fixed {
            return bad("fixed-step Radau5 needs Options::h0".to_string());
        }
        if opts.h_max.is_nan() || opts.h_max <= 0.0 {
            return bad(format!(
                "h_max must be > 0 (or infinity), got {}",
                opts.h_max
            ));
        }
        if opts.max_steps == 0 {
            return bad("max_steps must be at least 1".to_string());
        }
        Ok(())
    }

    fn update_scal(&mut self) {
        for (s, y) in self.scal.iter_mut().zip(&self.y) {
            *s = self.atol + self.rtol * y.abs();
        }
    }

    /// Start at `(self.t, self.y)`: controller reset and starting step towards `t_end`.
    fn start<Sys: OdeSystem>(&mut self, sys: &Sys, t_end: f64) -> Result<(), SolverError> {
        self.t_prev = self.t;
        self.h_old = 0.0;
        self.first = true;
        self.reject = false;
        self.n_accepted = 0;
        self.h_acc = 0.0;
        self.err_acc = 1e-2;
        self.faccon = 1.0;
        self.theta = THET;
        self.jac_current = false;
        self.need_jac = true;
        self.lu_h = f64::NAN;
        self.cont.iter_mut().for_each(|v| *v = 0.0);
        self.update_scal();
        sys.rhs(self.t, &self.y, &mut self.f0);
        self.stats.rhs_evals += 1;
        if self.f0.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t: self.t });
        }
        let span = (t_end - self.t).abs();
        self.h = match self.opts.h0 {
            Some(h0) => h0,
            None => self.initial_step(sys, span),
        }
        .min(self.opts.h_max);
        if span > 0.0 {
            self.h = self.h.min(span);
        }
        Ok(())
    }

    /// Weighted RMS norm with the user's tolerances (starting-step heuristic).
    fn user_norm(&self, v: &[f64]) -> f64 {
        let mut s = 0.0;
        for (vi, yi) in v.iter().zip(&self.y) {
            let sk = self.opts.atol + self.opts.rtol * yi.abs();
            s += (vi / sk) * (vi / sk);
        }
        (s / self.n as f64).sqrt()
    }

    /// Hairer's starting-step heuristic (`hinit` of DOPRI5/DOP853) for order 5, as in
    /// Rodas; one right-hand-side evaluation.
    fn initial_step<Sys: OdeSystem>(&mut self, sys: &Sys, span: f64) -> f64 {
        let d0 = self.user_norm(&self.y);
        let d1 = self.user_norm(&self.f0);
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(self.opts.h_max);
        if span > 0.0 {
            h0 = h0.min(span);
        }
        for i in 0..self.n {
            self.tmp[i] = self.y[i] + h0 * self.f0[i];
        }
        sys.rhs(self.t + h0, &self.tmp, &mut self.tmp2);
        self.stats.rhs_evals += 1;
        for i in 0..self.n {
            self.tmp2[i] -= self.f0[i];
        }
        let d2 = self.user_norm(&self.tmp2) / h0;
        if !d2.is_finite() {
            return h0 * 1e-3;
        }
        let der12 = d1.max(d2);
        let h1 = if der12 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / 5.0)
        };
        // Near y = 0 with a large f (a restart on a zero of the state) the heuristic can
        // return a step below what t resolves; the controller grows a small step by 8 per
        // step, so a floor of 1e3 ulps of t costs a few steps only.
        (100.0 * h0).min(h1).max(1e3 * f64::EPSILON * self.t.abs())
    }

    /// Build and factor `E1` and `E2` for step `h`; `false` if singular.
    fn decompose(&mut self, h: f64) -> bool {
        let n = self.n;
        let fac1 = self.u1 / h;
        let alphn = self.alph / h;
        let betan = self.beta / h;
        self.stats.lu_decomps += 1;
        for i in 0..n {
            for j in 0..n {
                self.e1[i * n + j] = -self.jac[i * n + j];
            }
            self.e1[i * n + i] += fac1;
        }
        if !lu::factor(&mut self.e1, n, &mut self.piv1) {
            return false;
        }
        let m = 2 * n;
        self.e2.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            for j in 0..n {
                let a = -self.jac[i * n + j];
                self.e2[i * m + j] = a;
                self.e2[(n + i) * m + n + j] = a;
            }
            self.e2[i * m + i] += alphn;
            self.e2[(n + i) * m + n + i] += alphn;
            self.e2[i * m + n + i] = -betan;
            self.e2[(n + i) * m + i] = betan;
        }
        lu::factor(&mut self.e2, m, &mut self.piv2)
    }

    /// The simplified Newton iteration for a step of size `h` from `(t, y)`.
    fn newton<Sys: OdeSystem>(&mut self, sys: &Sys, h: f64) -> Newton {
        let n = self.n;
        let t = self.t;
        let (t_, ti) = (&coef::T, &coef::TI);
        let [c1, c2, _] = self.c;
        // Starting values.
        if self.first {
            self.z.iter_mut().for_each(|v| *v = 0.0);
            self.w.iter_mut().for_each(|v| *v = 0.0);
        } else {
            let c3q = h / self.h_old;
            let cq = [c1 * c3q, c2 * c3q, c3q];
            let (c1m1, c2m1) = (c1 - 1.0, c2 - 1.0);
            for i in 0..n {
                let (ak1, ak2, ak3) = (self.cont[i], self.cont[n + i], self.cont[2 * n + i]);
                let mut zi = [0.0; 3];
                for k in 0..3 {
                    zi[k] = cq[k] * (ak1 + (cq[k] - c2m1) * (ak2 + (cq[k] - c1m1) * ak3));
                    self.z[k * n + i] = zi[k];
                }
                for (k, row) in ti.iter().enumerate() {
                    self.w[k * n + i] = row[0] * zi[0] + row[1] * zi[1] + row[2] * zi[2];
                }
            }
        }
        let fac1 = self.u1 / h;
        let alphn = self.alph / h;
        let betan = self.beta / h;
        self.faccon = self.faccon.max(f64::EPSILON).powf(0.8);
        self.theta = THET;
        // The fixed-step mode iterates to convergence (no step-size reduction for slow
        // convergence) with more iterations allowed.
        let nit = if self.fixed { 4 * NIT } else { NIT };
        let mut newt = 0;
        let mut dynold = 0.0;
        let mut thqold = 0.0;
        loop {
            if newt >= nit {
                return Newton::Failed;
            }
            // Stage derivatives.
            for k in 0..3 {
                for i in 0..n {
                    self.tmp[i] = self.y[i] + self.z[k * n + i];
                }
                sys.rhs(
                    t + self.c[k] * h,
                    &self.tmp,
                    &mut self.fz[k * n..(k + 1) * n],
                );
            }
            self.stats.rhs_evals += 3;
            // Right-hand sides of the transformed systems.
            for i in 0..n {
                let (a1, a2, a3) = (self.fz[i], self.fz[n + i], self.fz[2 * n + i]);
                let r1 = ti[0][0] * a1 + ti[0][1] * a2 + ti[0][2] * a3;
                let r2 = ti[1][0] * a1 + ti[1][1] * a2 + ti[1][2] * a3;
                let r3 = ti[2][0] * a1 + ti[2][1] * a2 + ti[2][2] * a3;
                let (w1, w2, w3) = (self.w[i], self.w[n + i], self.w[2 * n + i]);
                self.tmp[i] = r1 - fac1 * w1;
                self.tmp2[i] = r2 - alphn * w2 + betan * w3;
                self.tmp3[i] = r3 - alphn * w3 - betan * w2;
            }
            if self
                .tmp
                .iter()
                .chain(&self.tmp2)
                .chain(&self.tmp3)
                .any(|v| !v.is_finite())
            {
                return Newton::NonFinite;
            }
            lu::solve(&self.e1, n, &self.piv1, &mut self.tmp);
            // Complex system in real form: unknowns (re, im) stacked.
            let mut b = std::mem::take(&mut self.fz);
            b[..n].copy_from_slice(&self.tmp2);
            b[n..2 * n].copy_from_slice(&self.tmp3);
            lu::solve(&self.e2, 2 * n, &self.piv2, &mut b[..2 * n]);
            self.tmp2.copy_from_slice(&b[..n]);
            self.tmp3.copy_from_slice(&b[n..2 * n]);
            self.fz = b;
            newt += 1;
            let mut dyno = 0.0;
            for i in 0..n {
                let s = self.scal[i];
                dyno += (self.tmp[i] / s).powi(2)
                    + (self.tmp2[i] / s).powi(2)
                    + (self.tmp3[i] / s).powi(2);
            }
            let dyno = (dyno / (3 * n) as f64).sqrt();
            if !dyno.is_finite() {
                return Newton::NonFinite;
            }
            if newt > 1 && newt < nit {
                let thq = dyno / dynold;
                self.theta = if newt == 2 {
                    thq
                } else {
                    (thq * thqold).sqrt()
                };
                thqold = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let left = nit as i32 - 1 - newt as i32;
                    let dyth = self.faccon * dyno * self.theta.powi(left) / self.fnewt;
                    if dyth >= 1.0 && !self.fixed {
                        let qnewt = dyth.clamp(1e-4, 20.0);
                        let hhfac = 0.8 * qnewt.powf(-1.0 / (4.0 + left as f64));
                        return Newton::Slow(hhfac);
                    }
                } else {
                    return Newton::Failed;
                }
            }
            dynold = dyno.max(f64::EPSILON);
            for i in 0..n {
                let w1 = self.w[i] + self.tmp[i];
                let w2 = self.w[n + i] + self.tmp2[i];
                let w3 = self.w[2 * n + i] + self.tmp3[i];
                self.w[i] = w1;
                self.w[n + i] = w2;
                self.w[2 * n + i] = w3;
                self.z[i] = t_[0][0] * w1 + t_[0][1] * w2 + t_[0][2] * w3;
                self.z[n + i] = t_[1][0] * w1 + t_[1][1] * w2 + t_[1][2] * w3;
                self.z[2 * n + i] = t_[2][0] * w1 + w2;
            }
            // radau5.f accepts a single iteration when `faccon` (carried over from the last
            // step's rate) says so; we require a measured rate (two iterations), see the
            // module documentation.
            if newt >= self.min_newton && self.faccon * dyno <= self.fnewt {
                return Newton::Converged(newt);
            }
        }
    }

    /// Hairer's error estimate (radau5.f's `ESTRAD`) for the converged step of size `h`.
    fn estimate<Sys: OdeSystem>(&mut self, sys: &Sys, h: f64) -> f64 {
        let n = self.n;
        let [d1, d2, d3] = self.dd;
        for i in 0..n {
            let v = (d1 * self.z[i] + d2 * self.z[n + i] + d3 * self.z[2 * n + i]) / h;
            self.tmp2[i] = v;
            self.tmp[i] = v + self.f0[i];
        }
        lu::solve(&self.e1, n, &self.piv1, &mut self.tmp);
        let rms = |v: &[f64], s: &[f64]| {
            let mut e = 0.0;
            for (vi, si) in v.iter().zip(s) {
                e += (vi / si) * (vi / si);
            }
            (e / n as f64).sqrt().max(1e-10)
        };
        let mut err = rms(&self.tmp, &self.scal);
        if err >= 1.0 && (self.first || self.reject) {
            for i in 0..n {
                self.tmp3[i] = self.y[i] + self.tmp[i];
            }
            sys.rhs(self.t, &self.tmp3, &mut self.tmp);
            self.stats.rhs_evals += 1;
            for i in 0..n {
                self.tmp[i] += self.tmp2[i];
            }
            lu::solve(&self.e1, n, &self.piv1, &mut self.tmp);
            err = rms(&self.tmp, &self.scal);
        }
        if err.is_nan() {
            f64::INFINITY
        } else {
            err
        }
    }

    /// After a failed trial: retry with step `h_new`, with a new Jacobian unless the
    /// current one is at this point.
    fn retry(&mut self, h_new: f64) {
        self.stats.rejected += 1;
        self.reject = true;
        self.h = h_new;
        if !self.jac_current {
            self.need_jac = true;
        }
    }
}

impl Stepper for Radau5 {
    fn init<Sys: OdeSystem>(
        &mut self,
        sys: &Sys,
        t0: f64,
        y0: &[f64],
        t_end: f64,
        opts: &Options,
    ) -> Result<(), SolverError> {
        self.check_options(opts)?;
        let n = sys.dim();
        if n == 0 {
            return Err(SolverError::InvalidInput(
                "the system has dimension 0".to_string(),
            ));
        }
        if !(t0.is_finite() && t_end.is_finite()) {
            return Err(SolverError::InvalidInput(format!(
                "t0 and t_end must be finite, got {t0} and {t_end}"
            )));
        }
        if t_end <= t0 {
            return Err(SolverError::InvalidInput(format!(
                "time runs forward only: t_end = {t_end} must exceed t0 = {t0}"
            )));
        }
        self.n = n;
        check_state(self.n, t0, y0)?;
        self.opts = opts.clone();
        // radau5.f's tolerance transformation and Newton tolerance.
        let expm = 2.0 / 3.0;
        if opts.rtol > 0.0 {
            self.rtol = 0.1 * opts.rtol.powf(expm);
            self.atol = self.rtol * (opts.atol / opts.rtol);
        } else {
            self.rtol = 0.0;
            self.atol = 0.1 * opts.atol.powf(expm);
        }
        let tolst = if opts.rtol > 0.0 {
            self.rtol
        } else {
            self.atol.min(0.1)
        };
        self.fnewt = (10.0 * f64::EPSILON / tolst).max(0.03f64.min(tolst.sqrt()));
        self.c = [coef::c1(), coef::c2(), 1.0];
        self.dd = coef::dd();
        (self.u1, self.alph, self.beta) = coef::eig();
        self.t = t0;
        self.y = y0.to_vec();
        self.f0 = vec![0.0; n];
        self.jac = vec![0.0; n * n];
        self.e1 = vec![0.0; n * n];
        self.piv1 = vec![0; n];
        self.e2 = vec![0.0; 4 * n * n];
        self.piv2 = vec![0; 2 * n];
        self.z = vec![0.0; 3 * n];
        self.w = vec![0.0; 3 * n];
        self.fz = vec![0.0; 3 * n];
        self.cont = vec![0.0; 3 * n];
        self.scal = vec![0.0; n];
        self.tmp = vec![0.0; n];
        self.tmp2 = vec![0.0; n];
        self.tmp3 = vec![0.0; n];
        self.stats = Stats::default();
        self.newton_failures = 0;
        if self.min_newton == 0 {
            self.min_newton = 2;
        }
        self.initialized = true;
        self.start(sys, t_end)
    }

    fn step<Sys: OdeSystem>(&mut self, sys: &Sys, t_stop: f64) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Radau5::step called before init".to_string(),
            ));
        }
        if t_stop.is_nan() || t_stop <= self.t || !t_stop.is_finite() {
            return Err(SolverError::InvalidInput(format!(
                "t_stop = {t_stop} must be finite and beyond t = {}",
                self.t
            )));
        }
        let t = self.t;
        if self.f0.iter().any(|v| !v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        let n = self.n;
        let mut n_singular = 0;
        let mut n_non_finite = 0;
        loop {
            if self.need_jac {
                self.stats.jac_evals += 1;
                self.stats.rhs_evals += sys.jacobian(t, &self.y, &self.f0, &mut self.jac);
                if self.jac.iter().any(|v| !v.is_finite()) {
                    return Err(SolverError::NonFinite { t });
                }
                self.jac_current = true;
                self.need_jac = false;
                self.lu_h = f64::NAN;
            }
            if self.stats.steps + self.stats.rejected >= self.opts.max_steps {
                return Err(SolverError::MaxSteps {
                    t,
                    max_steps: self.opts.max_steps,
                });
            }
            let mut h = self.h.min(self.opts.h_max);
            let mut last = false;
            if t + h * 1.0001 >= t_stop {
                h = t_stop - t;
                last = true;
            }
            if h.is_nan() || h <= 0.0 || 0.1 * h <= t.abs() * f64::EPSILON {
                return Err(if n_non_finite > 0 {
                    SolverError::NonFinite { t }
                } else {
                    SolverError::StepSizeUnderflow { t, h }
                });
            }
            if h != self.lu_h {
                if !self.decompose(h) {
                    self.lu_h = f64::NAN;
                    n_singular += 1;
                    if n_singular >= MAX_SINGULAR {
                        return Err(SolverError::SingularMatrix { t });
                    }
                    self.retry(0.5 * h);
                    continue;
                }
                self.lu_h = h;
            }
            let newt = match self.newton(sys, h) {
                Newton::Converged(k) => k,
                Newton::Slow(hhfac) => {
                    self.newton_failures += 1;
                    self.retry(hhfac * h);
                    continue;
                }
                Newton::Failed => {
                    self.newton_failures += 1;
                    self.retry(0.5 * h);
                    continue;
                }
                Newton::NonFinite => {
                    n_non_finite += 1;
                    if n_non_finite >= MAX_NON_FINITE {
                        return Err(SolverError::NonFinite { t });
                    }
                    self.retry(h / FACL);
                    continue;
                }
            };
            let err = if self.fixed {
                0.0
            } else {
                self.estimate(sys, h)
            };
            if !err.is_finite() {
                n_non_finite += 1;
                if n_non_finite >= MAX_NON_FINITE {
                    return Err(SolverError::NonFinite { t });
                }
                self.retry(h / FACL);
                continue;
            }
            let fac = SAFE.min(SAFE * (1 + 2 * NIT) as f64 / (newt + 2 * NIT) as f64);
            let mut quot = (err.powf(0.25) / fac).clamp(FACR, FACL);
            let mut h_new = h / quot;
            if err < 1.0 {
                // Accepted.
                self.first = false;
                self.n_accepted += 1;
                if self.n_accepted > 1 {
                    // Gustafsson's predictive controller.
                    let facgus = (self.h_acc / h) * (err * err / self.err_acc).powf(0.25) / SAFE;
                    quot = quot.max(facgus.clamp(FACR, FACL));
                    h_new = h / quot;
                }
                self.h_acc = h;
                self.err_acc = err.max(1e-2);
                let t_new = if last { t_stop } else { t + h };
                let (c1, c2) = (self.c[0], self.c[1]);
                let (c1m1, c2m1, c1mc2) = (c1 - 1.0, c2 - 1.0, c1 - c2);
                for i in 0..n {
                    let (z1, z2, z3) = (self.z[i], self.z[n + i], self.z[2 * n + i]);
                    self.y[i] += z3;
                    let k1 = (z2 - z3) / c2m1;
                    let ak = (z1 - z2) / c1mc2;
                    let acont3 = (ak - z1 / c1) / c2;
                    let k2 = (ak - k1) / c1m1;
                    self.cont[i] = k1;
                    self.cont[n + i] = k2;
                    self.cont[2 * n + i] = k2 - acont3;
                }
                self.t_prev = t;
                self.t = t_new;
                self.h_old = h;
                self.update_scal();
                self.jac_current = false;
                sys.rhs(self.t, &self.y, &mut self.f0);
                self.stats.rhs_evals += 1;
                self.stats.steps += 1;
                if self.fixed {
                    h_new = h;
                }
                h_new = h_new.min(self.opts.h_max);
                if self.reject {
                    h_new = h_new.min(h);
                }
                self.reject = false;
                let qt = h_new / h;
                let fast = self.theta <= THET;
                if !(fast && (QUOT1..=QUOT2).contains(&qt)) || self.fixed {
                    self.h = h_new;
                } else {
                    self.h = h;
                }
                if self.fixed && last {
                    // Keep the fixed step for a later span (the last one was cut).
                    self.h = self.h.max(self.opts.h0.unwrap_or(h));
                }
                self.need_jac = !fast;
                return Ok(());
            }
            // Rejected by the error test.
            let h_next = if self.first { 0.1 * h } else { h_new };
            self.retry(h_next);
        }
    }

    fn restart<Sys: OdeSystem>(&mut self, sys: &Sys, t: f64, y: &[f64]) -> Result<(), SolverError> {
        if !self.initialized {
            return Err(SolverError::InvalidInput(
                "Radau5::restart called before init".to_string(),
            ));
        }
        check_state(self.n, t, y)?;
        self.t = t;
        self.y.copy_from_slice(y);
        self.start(sys, f64::INFINITY)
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
        let n = self.n;
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out[..n].copy_from_slice(&self.y);
            return;
        }
        let s = (t - self.t) / h;
        let (c1m1, c2m1) = (self.c[0] - 1.0, self.c[1] - 1.0);
        for (i, o) in out.iter_mut().enumerate().take(n) {
            *o = self.y[i]
                + s * (self.cont[i]
                    + (s - c2m1) * (self.cont[n + i] + (s - c1m1) * self.cont[2 * n + i]));
        }
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Radau IIA matrix `A` (Hairer-Wanner, Table IV.5.6).
    fn radau_a() -> [[f64; 3]; 3] {
        let s6 = 6f64.sqrt();
        [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ]
    }

    fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    }

    #[test]
    fn transformation_diagonalises_the_inverse_radau_matrix() {
        let id = mul(&coef::TI, &coef::T);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((id[i][j] - e).abs() < 1e-15, "{id:?}");
            }
        }
        // A T = T Lambda^-1, i.e. TI A T = Lambda^-1 with
        // Lambda = [[u1, 0, 0], [0, alph, -beta], [0, beta, alph]].
        let (u1, alph, beta) = coef::eig();
        let lam = [[u1, 0.0, 0.0], [0.0, alph, -beta], [0.0, beta, alph]];
        let a = radau_a();
        // TI A^-1 T = Lambda  <=>  A T Lambda = T.
        let atl = mul(&mul(&a, &coef::T), &lam);
        for i in 0..3 {
            for j in 0..3 {
                assert!((atl[i][j] - coef::T[i][j]).abs() < 1e-15, "{atl:?}");
            }
        }
        // Row sums of A are the nodes.
        let c = [coef::c1(), coef::c2(), 1.0];
        for i in 0..3 {
            let s: f64 = a[i].iter().sum();
            assert!((s - c[i]).abs() < 1e-15);
        }
        assert!((u1 - 3.637834252744496).abs() < 1e-13, "{u1}");
    }
}
