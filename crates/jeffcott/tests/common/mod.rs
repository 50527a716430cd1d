//! Set-up shared by the stiff-solver tests (`ode_rodas`, `ode_radau`): a system from
//! closures with optional analytic Jacobian and `df/dt`, and tolerance options.
#![allow(dead_code)] // each test file uses a part

use jeffcott::ode::{forward_difference_jacobian, OdeSystem, Options};

pub type F<'a> = Box<dyn Fn(f64, &[f64], &mut [f64]) + 'a>;

/// A system from closures; the Jacobian and `df/dt` are analytic when given.
pub struct FnSys<'a> {
    n: usize,
    f: F<'a>,
    jac: Option<F<'a>>,
    ft: Option<F<'a>>,
}

impl<'a> FnSys<'a> {
    pub fn new(n: usize, f: impl Fn(f64, &[f64], &mut [f64]) + 'a) -> Self {
        FnSys {
            n,
            f: Box::new(f),
            jac: None,
            ft: None,
        }
    }
    pub fn jac(mut self, j: impl Fn(f64, &[f64], &mut [f64]) + 'a) -> Self {
        self.jac = Some(Box::new(j));
        self
    }
    pub fn ft(mut self, j: impl Fn(f64, &[f64], &mut [f64]) + 'a) -> Self {
        self.ft = Some(Box::new(j));
        self
    }
    /// Autonomous: `df/dt = 0` at no cost.
    pub fn autonomous(self) -> Self {
        self.ft(|_, _, d| d.iter_mut().for_each(|v| *v = 0.0))
    }
}

impl OdeSystem for FnSys<'_> {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&self, t: f64, y: &[f64], dydt: &mut [f64]) {
        (self.f)(t, y, dydt)
    }
    fn jacobian(&self, t: f64, y: &[f64], f: &[f64], jac: &mut [f64]) -> u64 {
        match &self.jac {
            Some(j) => {
                j(t, y, jac);
                0
            }
            None => forward_difference_jacobian(self, t, y, f, jac),
        }
    }
    fn time_derivative(&self, t: f64, y: &[f64], f: &[f64], dfdt: &mut [f64]) -> u64 {
        match &self.ft {
            Some(g) => {
                g(t, y, dfdt);
                0
            }
            None => {
                let h = f64::EPSILON.sqrt() * t.abs().max(1.0);
                let mut f1 = vec![0.0; self.n];
                self.rhs(t + h, y, &mut f1);
                for i in 0..self.n {
                    dfdt[i] = (f1[i] - f[i]) / h;
                }
                1
            }
        }
    }
}

/// Adaptive steps with these tolerances.
pub fn opts(rtol: f64, atol: f64) -> Options {
    Options {
        rtol,
        atol,
        ..Options::default()
    }
}
