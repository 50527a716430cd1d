//! Forward-mode dual numbers with `N` tangent directions: `x + sum_k d_k eps_k`,
//! `eps_j eps_k = 0`. Evaluating a vector field on duals seeded with the unit vectors gives
//! its exact Jacobian (to round-off), which the variational equations need: no difference
//! quotients inside the monodromy.

#![allow(clippy::needless_range_loop)]

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value and its `N` directional derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub v: f64,
    /// The derivatives.
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// A constant (zero derivatives).
    #[inline]
    pub fn c(v: f64) -> Self {
        Dual { v, d: [0.0; N] }
    }
    /// The `k`-th independent variable with value `v`.
    #[inline]
    pub fn var(v: f64, k: usize) -> Self {
        let mut d = [0.0; N];
        d[k] = 1.0;
        Dual { v, d }
    }
    #[inline]
    fn chain(self, v: f64, dv: f64) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x *= dv;
        }
        Dual { v, d }
    }
    /// `sin` and `cos` together.
    #[inline]
    pub fn sin_cos(self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c), self.chain(c, -s))
    }
    /// `self^2`.
    #[inline]
    pub fn sq(self) -> Self {
        self * self
    }
    /// `sqrt(self)` (for `self > 0`).
    #[inline]
    pub fn sqrt(self) -> Self {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r)
    }
    /// `|self|` (derivative `sgn(v)`, 0 at 0).
    #[inline]
    pub fn abs(self) -> Self {
        if self.v < 0.0 {
            -self
        } else {
            self
        }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for k in 0..N {
            self.d[k] += o.d[k];
        }
        self
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: Self) -> Self {
        self.v -= o.v;
        for k in 0..N {
            self.d[k] -= o.d[k];
        }
        self
    }
}
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; N];
        for k in 0..N {
            d[k] = self.d[k] * o.v + self.v * o.d[k];
        }
        Dual { v: self.v * o.v, d }
    }
}
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        let v = self.v * inv;
        let mut d = [0.0; N];
        for k in 0..N {
            d[k] = (self.d[k] - v * o.d[k]) * inv;
        }
        Dual { v, d }
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.chain(-self.v, -1.0)
    }
}
impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: f64) -> Self {
        self.v += o;
        self
    }
}
impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: f64) -> Self {
        self.v -= o;
        self
    }
}
impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        self.chain(self.v * o, o)
    }
}
impl<const N: usize> Mul<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn mul(self, o: Dual<N>) -> Dual<N> {
        o * self
    }
}
impl<const N: usize> Add<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn add(self, o: Dual<N>) -> Dual<N> {
        o + self
    }
}
impl<const N: usize> Sub<Dual<N>> for f64 {
    type Output = Dual<N>;
    #[inline]
    fn sub(self, o: Dual<N>) -> Dual<N> {
        -o + self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_closed_form() {
        // f(x, y) = sin(x) y^2 / (1 + x y) - 3 x: partials in closed form.
        let (x, y) = (0.7, -1.6); // 1 + x y = -0.12: derivatives of order 100
        let (dx, dy) = (Dual::<2>::var(x, 0), Dual::<2>::var(y, 1));
        let f = dx.sin_cos().0 * dy.sq() / (1.0 + dx * dy) - 3.0 * dx;
        let den = 1.0 + x * y;
        let fx = x.cos() * y * y / den - x.sin() * y * y * y / (den * den) - 3.0;
        let fy = x.sin() * (2.0 * y * den - y * y * x) / (den * den);
        // Forward mode is exact up to round-off: a few ulps relative to the terms.
        assert!((f.v - (x.sin() * y * y / den - 3.0 * x)).abs() < 1e-14);
        assert!((f.d[0] - fx).abs() < 1e-13 && (f.d[1] - fy).abs() < 1e-13);
        // sqrt(x^2 + y^2): the radius's partials are x / r and y / r.
        let r = (dx.sq() + dy.sq()).sqrt();
        let r0 = x.hypot(y);
        assert!((r.v - r0).abs() < 1e-15);
        assert!((r.d[0] - x / r0).abs() < 1e-15 && (r.d[1] - y / r0).abs() < 1e-15);
    }
}
