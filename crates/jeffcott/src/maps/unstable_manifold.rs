//! The growth phase of the limit-cycle decision in closed form: the equilibrium's
//! two-dimensional unstable manifold and its reduced flow to third order, and where the
//! perturbed equilibrium's orbit reaches a point of it.
//!
//! At a Hopf-unstable forward whirl with exactly one unstable complex pair
//! `lambda = re + i im` the perturbed equilibrium (`gamma`, `theta` each increased by the
//! perturbation `e`, [`super::limit_cycle`]) first grows as the linearisation says: its
//! component `c` along the eigenvector `v` grows as `c exp(lambda t)`, the rest decays. For
//! `re` small that growth from `e` to an amplitude where anything nonlinear happens is most
//! of the transient (`ln(1/e)/re`, 9 growth lengths of the 5 to 10 of a lift-off cell:
//! docs/maps.md). Here it is skipped in closed form. In the rotating frame (`gamma_hat =
//! gamma - Omega tau - gamma_o`, where the rigid model of Eqs. (12)-(14) is autonomous,
//! `F(0) = 0`) the unstable manifold is parameterised to third order, with the one
//! resonant cubic term in the reduced dynamics (the parameterisation method of Cabre,
//! Fontich and de la Llave in its normal-form style; Haro et al., "The Parameterization
//! Method for Invariant Manifolds", Springer 2016):
//!
//! ```text
//! W(z) = z v + z^2 h20 + z^3 h30 + z^2 conj(z) h21 + conj(...) + |z|^2 h11,
//! z' = lambda z + g21 z |z|^2,
//! (2 lambda - J) h20 = B(v, v) / 2,   (2 re - J) h11 = B(v, conj v),
//! (3 lambda - J) h30 = B(v, h20) + C(v, v, v) / 6,
//! N21 = B(v, h11) + B(conj v, h20) + C(v, v, conj v) / 2,   g21 = w.N21 / w.v,
//! (lambda + 2 re - J) h21 = N21 - g21 v   (h21 without a v component),
//! ```
//!
//! `J`, `B`, `C` the first three derivatives of `F` at the whirl (central differences), `w`
//! the left eigenvector. The `z^2 conj(z)` term is the resonant one (`2 lambda + conj
//! lambda` is within `2 re` of `lambda`): its `v` part goes into the reduced dynamics as
//! `g21` (the first Lyapunov coefficient is `Re g21 / im` at a Hopf point), whose flow is
//! in closed form (`|z|^2` obeys a Bernoulli equation, the phase its integral). The orbit
//! of the perturbed equilibrium is, up to its decaying stable components and the
//! fourth-order terms, `W(z(t))` from `z(0) = c`; it is taken at the time `t_s` where
//! `2 |z| = A`, the largest amplitude of a ladder (below nine tenths of the small cycle
//! `|z|^2 = -re / Re g21` if `Re g21 < 0`) whose *defect* `F(W(z)) - DW(z) z'`
//! (`O(|z|^4)`, the amount by which `W` fails to be invariant) stays below a tenth of the perturbation
//! times `|Re lambda_3|` (the slowest stable eigenvalue) on eight phases of `z`, and where
//! `F_n` on those eight points stays above half the equilibrium's. The decision then
//! integrates from `(t_s, W(z(t_s)))`.
//!
//! Why the fate is the same: with one unstable pair, every orbit on the 2-D unstable
//! manifold spirals out from the equilibrium and they all share one fate (rule C's picture,
//! docs/maps.md), and the perturbed equilibrium's orbit converges onto that manifold as its
//! stable components decay. The start lies off the manifold, transversally, by about the
//! defect over the distance of the stable eigenvalues from the tangent dynamics (at least
//! `|Re lambda_3|`): less than a tenth of what the perturbation itself puts off it (its
//! shift along the manifold only moves the phase and the time); the cells whose fate that can
//! change are the ones whose fate a tenfold smaller perturbation or a tighter tolerance
//! changes too (docs/maps.md, "How far the decision is converged"). The agreement with the
//! integrated growth is measured in docs/maps.md ("The growth in closed form") and tested
//! in `tests/unstable_manifold.rs`.
//!
//! Written by hand: two 4x4 complex eigenvectors, four 4x4 complex solves and a few
//! difference quotients, which no crate offers as a unit (nalgebra gives the eigenvalues
//! only, [`crate::stability`]).

use crate::forward_whirl::ForwardWhirl;
use crate::model::{ContactModel, RigidContactModel};
use crate::params::Params;
use crate::stability::{central_jacobian, Eigen};
use nalgebra::{Complex, DMatrix, DVector};

type C = Complex<f64>;

/// Amplitudes `2 |z|` tried, largest first.
const LADDER: [f64; 10] = [0.2, 0.14, 0.1, 0.07, 0.05, 0.035, 0.02, 0.01, 0.005, 0.002];
/// The largest start radius as a fraction of the small cycle's, where there is one.
const CYCLE_FRACTION: f64 = 0.9;
/// Phases of `z` on which the defect and `F_n` are checked.
const PHASES: usize = 8;
/// The defect bound as a fraction of the slowest decay rate `|Re lambda_3|` times the
/// perturbation.
const DEFECT_FRACTION: f64 = 0.1;
/// Smallest `F_n` on the checked points, as a fraction of the equilibrium's.
const F_N_FRACTION: f64 = 0.5;

/// Where the decision starts after the closed-form growth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ManifoldStart {
    /// Time reached in closed form, `t_s`.
    pub t: f64,
    /// The rigid-model state `[gamma, theta, gamma', theta']` at `t_s`.
    pub y: [f64; 4],
    /// `2 |z(t_s)|`.
    pub amplitude: f64,
    /// Largest defect (max-norm) on the checked points at that amplitude.
    pub defect: f64,
}

/// The third-order unstable manifold of a whirl with one unstable complex pair.
#[derive(Clone, Debug)]
pub struct UnstableManifold {
    /// The whirl's state at `tau = 0`.
    eq: [f64; 4],
    omega: f64,
    lambda: C,
    /// Eigenvector, largest component 1.
    v: [C; 4],
    h20: [C; 4],
    h11: [f64; 4],
    h30: [C; 4],
    h21: [C; 4],
    /// The resonant coefficient of the reduced dynamics.
    g21: C,
    /// Left eigenvector, `w^T J = lambda w^T`.
    w: [C; 4],
    model: RigidContactModel,
    /// The field at the whirl, `f(0, eq)` ([`Field`]).
    f0: [f64; 4],
    f_n_eq: f64,
    /// `|Re lambda_3|`, the slowest decay of the stable eigenvalues.
    decay: f64,
}

impl UnstableManifold {
    /// The manifold at whirl `w` with leading eigenvalues `eig`; `None` unless exactly one
    /// complex pair is unstable (`eig` sorted by decreasing real part) and the whirl is in
    /// contact.
    pub fn new(p: &Params, wh: &ForwardWhirl, eig: &Eigen) -> Option<Self> {
        let (re, im) = (eig.max_re(), eig.leading_im());
        let third = eig.re.get(2).copied().unwrap_or(f64::NEG_INFINITY);
        if !(re > 0.0 && im > 0.0 && third < 0.0 && wh.f_n > 0.0) {
            return None;
        }
        let model = RigidContactModel::new(*p).ok()?;
        let eq = wh.state(p);
        let field = Field::new(&model, eq);
        let jac = central_jacobian(
            |d, f| {
                field.eval(d, f);
            },
            &[0.0; 4],
        );
        let j = DMatrix::from_row_slice(4, 4, &jac).map(|x| C::new(x, 0.0));
        let lambda = C::new(re, im);
        let v = null_vector(&j, lambda)?;
        let w = null_vector(&j.transpose(), lambda)?;
        let k = Coefficients::new(&field, &j, lambda, v, w)?;
        let f0 = field.f0;
        Some(UnstableManifold {
            eq,
            omega: p.omega,
            lambda,
            v,
            h20: k.h20,
            h11: k.h11,
            h30: k.h30,
            h21: k.h21,
            g21: k.g21,
            w,
            f0,
            f_n_eq: wh.f_n,
            decay: -third,
            model,
        })
    }

    /// `W(z)`, the deviation from the whirl in the rotating frame.
    pub fn point(&self, z: C) -> [f64; 4] {
        let (z2, r2) = (z * z, z.norm_sqr());
        let (z3, z2zb) = (z2 * z, z2 * z.conj());
        std::array::from_fn(|k| {
            2.0 * (z * self.v[k] + z2 * self.h20[k] + z3 * self.h30[k] + z2zb * self.h21[k]).re
                + r2 * self.h11[k]
        })
    }

    /// The reduced dynamics `z' = lambda z + g21 z |z|^2`.
    pub fn z_dot(&self, z: C) -> C {
        self.lambda * z + self.g21 * z * z.norm_sqr()
    }

    /// The resonant coefficient `g21` of the reduced dynamics.
    pub fn g21(&self) -> C {
        self.g21
    }

    /// The defect `F(W(z)) - DW(z) z'` (max-norm).
    pub fn defect(&self, z: C) -> f64 {
        self.defect_and_f_n(z).0
    }

    /// The defect at `z` and `F_n` at the point `W(z)`, from one evaluation of the field.
    fn defect_and_f_n(&self, z: C) -> (f64, f64) {
        let field = Field {
            model: &self.model,
            eq: self.eq,
            f0: self.f0,
        };
        let mut f = [0.0; 4];
        let f_n = field.eval(&self.point(z), &mut f);
        let zd = self.z_dot(z);
        let (two, three) = (C::new(2.0, 0.0), C::new(3.0, 0.0));
        let (d20, d11) = (two * z * zd, 2.0 * (z.conj() * zd).re);
        let d30 = three * z * z * zd;
        let d21 = two * z.norm_sqr() * zd + z * z * zd.conj();
        let defect = (0..4)
            .map(|k| {
                let dw = 2.0
                    * (zd * self.v[k] + d20 * self.h20[k] + d30 * self.h30[k] + d21 * self.h21[k])
                        .re
                    + d11 * self.h11[k];
                (f[k] - dw).abs()
            })
            .fold(0.0, f64::max);
        (defect, f_n)
    }

    /// The reduced flow from `z(0) = c` at time `t`, in closed form: `u = |z|^2` solves
    /// `u' = 2 re u + 2 a u^2` (`a = Re g21`), the phase `(arg z)' = im + Im(g21) u`.
    /// `None` where `u` has blown up (`a > 0`) by `t`.
    pub fn flow(&self, c: C, t: f64) -> Option<C> {
        let (re, im) = (self.lambda.re, self.lambda.im);
        let (a, b) = (self.g21.re, self.g21.im);
        let u0 = c.norm_sqr();
        let q = u0 * (2.0 * re * t).exp_m1() / re;
        let den = 1.0 - a * q;
        if !(den > 0.0) {
            return None;
        }
        let u = u0 * (2.0 * re * t).exp() / den;
        let integral = if (a * q).abs() < 1e-12 {
            0.5 * q
        } else {
            -(-a * q).ln_1p() / (2.0 * a)
        };
        Some(C::from_polar(u.sqrt(), c.arg() + im * t + b * integral))
    }

    /// The time at which the reduced flow from `c` reaches radius `r`; `None` if it does
    /// not (beyond the small cycle, or `r <= |c|`).
    pub fn time_to(&self, c: C, r: f64) -> Option<f64> {
        let (re, a) = (self.lambda.re, self.g21.re);
        let (u0, u) = (c.norm_sqr(), r * r);
        let e = u * (re + a * u0) / (u0 * (re + a * u));
        let t = e.ln() / (2.0 * re);
        (re + a * u > 0.0 && t > 0.0 && t.is_finite()).then_some(t)
    }

    /// The coordinate `c` of a deviation `d` along `v` (`d = c v + conj(c v) + stable`).
    pub fn coordinate(&self, d: &[f64; 4]) -> C {
        let num: C = (0..4).map(|k| self.w[k] * d[k]).sum();
        num / dot(&self.w, &self.v)
    }

    /// The rigid-model state at time `t` of the point `W(z)` (rotating frame undone).
    pub fn state(&self, t: f64, z: C) -> [f64; 4] {
        let d = self.point(z);
        let mut y = self.eq;
        for k in 0..4 {
            y[k] += d[k];
        }
        y[0] += self.omega * t;
        y
    }

    /// The closed-form growth from the whirl perturbed by `d`: the state at time `t` of
    /// `W(z(t))`, `z(0) = c`. Valid while `2 |z(t)|` is at most a start's amplitude.
    pub fn growth(&self, d: &[f64; 4], t: f64) -> Option<[f64; 4]> {
        Some(self.state(t, self.flow(self.coordinate(d), t)?))
    }

    /// Where the orbit from the whirl perturbed by `d` reaches the largest amplitude of the
    /// ladder that passes (module doc); `None` if none passes or it is reached at once.
    pub fn start(&self, d: &[f64; 4], perturbation: f64) -> Option<ManifoldStart> {
        let c = self.coordinate(d);
        let bound = DEFECT_FRACTION * self.decay * perturbation;
        let cycle = -self.lambda.re / self.g21.re;
        for a in LADDER {
            let r = 0.5 * a;
            if cycle > 0.0 && r * r >= CYCLE_FRACTION * CYCLE_FRACTION * cycle {
                continue;
            }
            let Some(t) = self.time_to(c, r) else {
                continue;
            };
            if let Some(defect) = self.passes(r, bound) {
                return Some(ManifoldStart {
                    t,
                    y: self.state(t, self.flow(c, t)?),
                    amplitude: a,
                    defect,
                });
            }
        }
        None
    }

    /// The largest defect on the phases at radius `r`, if it is below `bound` and `F_n`
    /// stays above the fraction of the equilibrium's there.
    fn passes(&self, r: f64, bound: f64) -> Option<f64> {
        let mut worst = 0.0f64;
        for k in 0..PHASES {
            let z = C::from_polar(r, std::f64::consts::TAU * k as f64 / PHASES as f64);
            let (defect, f_n) = self.defect_and_f_n(z);
            if !(defect <= bound && f_n >= F_N_FRACTION * self.f_n_eq) {
                return None;
            }
            worst = worst.max(defect);
        }
        Some(worst)
    }

    /// The unstable eigenvalue.
    pub fn lambda(&self) -> C {
        self.lambda
    }

    /// Its eigenvector `v` (largest component 1).
    pub fn eigenvector(&self) -> [C; 4] {
        self.v
    }
}

/// The manifold's coefficients beyond the eigenvector (module doc's formulas).
struct Coefficients {
    h20: [C; 4],
    h11: [f64; 4],
    h30: [C; 4],
    h21: [C; 4],
    g21: C,
}

impl Coefficients {
    /// Order by order from the field's derivatives at the whirl: `J` (complex, `j`), the
    /// eigenpair `(lambda, v)` and the left eigenvector `w`.
    fn new(field: &Field<'_>, j: &DMatrix<C>, lambda: C, v: [C; 4], w: [C; 4]) -> Option<Self> {
        let re = lambda.re;
        let b_vv = field.bilinear_complex(v, v);
        let b_vvbar = field.bilinear_complex(v, conj(v));
        let h20 = solve(j, C::new(2.0, 0.0) * lambda, scale(b_vv, 0.5))?;
        let h11 = solve(j, C::new(2.0 * re, 0.0), b_vvbar)?.map(|c| C::new(c.re, 0.0));
        let (c_vvv, c_vvvbar) = field.cubic_terms(v);
        let n30 = add(field.bilinear_complex(v, h20), scale(c_vvv, 1.0 / 6.0));
        let n21 = add(
            add(
                field.bilinear_complex(v, h11),
                field.bilinear_complex(conj(v), h20),
            ),
            scale(c_vvvbar, 0.5),
        );
        let h30 = solve(j, C::new(3.0, 0.0) * lambda, n30)?;
        let g21 = dot(&w, &n21) / dot(&w, &v);
        let rhs: [C; 4] = std::array::from_fn(|k| n21[k] - g21 * v[k]);
        let h21 = solve(j, lambda + C::new(2.0 * re, 0.0), rhs)?;
        let along = dot(&w, &h21) / dot(&w, &v);
        Some(Coefficients {
            h20,
            h11: h11.map(|c| c.re),
            h30,
            h21: std::array::from_fn(|k| h21[k] - along * v[k]),
            g21,
        })
    }
}

/// The rigid model's field in the rotating frame at deviation `d` from the whirl `eq`:
/// `F(d) = f(0, eq + d) - f(0, eq)`, so `F(0) = 0` exactly; `f` with the parameters' law,
/// as [`crate::model::Regularised`] evaluates it.
struct Field<'m> {
    model: &'m RigidContactModel,
    eq: [f64; 4],
    f0: [f64; 4],
}

impl<'m> Field<'m> {
    fn new(model: &'m RigidContactModel, eq: [f64; 4]) -> Self {
        let mut f0 = [0.0; 4];
        let p = model.params();
        model.rhs_law(0.0, &eq, |v| p.mu_at(v), &mut f0);
        Field { model, eq, f0 }
    }

    /// `F(d)` into `out`; returns `F_n` at `eq + d`.
    fn eval(&self, d: &[f64], out: &mut [f64]) -> f64 {
        let y: [f64; 4] = std::array::from_fn(|k| self.eq[k] + d[k]);
        let p = self.model.params();
        let f_n = self.model.rhs_law(0.0, &y, |v| p.mu_at(v), out);
        for (o, f0) in out.iter_mut().zip(self.f0) {
            *o -= f0;
        }
        f_n
    }

    /// `B(u, u)` by the central second difference, step `h`.
    fn quadratic(&self, u: [f64; 4]) -> [f64; 4] {
        let n = u.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
        let h = f64::EPSILON.powf(0.25) / n;
        let (mut fp, mut fm) = ([0.0; 4], [0.0; 4]);
        self.eval(&u.map(|x| h * x), &mut fp);
        self.eval(&u.map(|x| -h * x), &mut fm);
        std::array::from_fn(|k| (fp[k] + fm[k]) / (h * h))
    }

    /// `B(x, y)` for real directions, by polarisation.
    fn bilinear(&self, x: [f64; 4], y: [f64; 4]) -> [f64; 4] {
        let p = self.quadratic(std::array::from_fn(|k| x[k] + y[k]));
        let m = self.quadratic(std::array::from_fn(|k| x[k] - y[k]));
        std::array::from_fn(|k| 0.25 * (p[k] - m[k]))
    }

    /// `C(u, u, u)` by the central third difference, step `h`.
    fn cubic(&self, u: [f64; 4]) -> [f64; 4] {
        let n = u.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
        let h = f64::EPSILON.powf(0.2) / n;
        let mut f = [[0.0; 4]; 4];
        for (i, s) in [2.0, 1.0, -1.0, -2.0].into_iter().enumerate() {
            self.eval(&u.map(|x| s * h * x), &mut f[i]);
        }
        std::array::from_fn(|k| {
            (f[0][k] - 2.0 * f[1][k] + 2.0 * f[2][k] - f[3][k]) / (2.0 * h * h * h)
        })
    }

    /// `C(v, v, v)` and `C(v, v, conj v)` for `v = a + i b`, from the cubic form at `a`,
    /// `b`, `a + b`, `a - b` by polarisation (`C(x, x, y) = (Q(x + y) - Q(x - y) - 2 Q(y))
    /// / 6`, `Q(u) = C(u, u, u)` odd).
    fn cubic_terms(&self, v: [C; 4]) -> ([C; 4], [C; 4]) {
        let (a, b) = (v.map(|c| c.re), v.map(|c| c.im));
        let qa = self.cubic(a);
        let qb = self.cubic(b);
        let qp = self.cubic(std::array::from_fn(|k| a[k] + b[k]));
        let qm = self.cubic(std::array::from_fn(|k| a[k] - b[k]));
        let aab: [f64; 4] = std::array::from_fn(|k| (qp[k] - qm[k] - 2.0 * qb[k]) / 6.0);
        let abb: [f64; 4] = std::array::from_fn(|k| (qp[k] + qm[k] - 2.0 * qa[k]) / 6.0);
        let vvv = std::array::from_fn(|k| C::new(qa[k] - 3.0 * abb[k], 3.0 * aab[k] - qb[k]));
        let vvvbar = std::array::from_fn(|k| C::new(qa[k] + abb[k], aab[k] + qb[k]));
        (vvv, vvvbar)
    }

    /// `B(x, y)` for complex directions, by bilinearity over the real and imaginary parts.
    fn bilinear_complex(&self, x: [C; 4], y: [C; 4]) -> [C; 4] {
        let (xr, xi) = (x.map(|c| c.re), x.map(|c| c.im));
        let (yr, yi) = (y.map(|c| c.re), y.map(|c| c.im));
        let rr = self.bilinear(xr, yr);
        let ii = self.bilinear(xi, yi);
        let ri = self.bilinear(xr, yi);
        let ir = self.bilinear(xi, yr);
        std::array::from_fn(|k| C::new(rr[k] - ii[k], ri[k] + ir[k]))
    }
}

fn add(x: [C; 4], y: [C; 4]) -> [C; 4] {
    std::array::from_fn(|k| x[k] + y[k])
}

fn dot(x: &[C; 4], y: &[C; 4]) -> C {
    (0..4).map(|k| x[k] * y[k]).sum()
}

fn conj(x: [C; 4]) -> [C; 4] {
    x.map(|c| c.conj())
}

fn scale(x: [C; 4], s: f64) -> [C; 4] {
    x.map(|c| c * s)
}

/// `(s I - J)^{-1} b`.
fn solve(j: &DMatrix<C>, s: C, b: [C; 4]) -> Option<[C; 4]> {
    let m = DMatrix::<C>::identity(4, 4) * s - j;
    let x = m.lu().solve(&DVector::from_column_slice(&b))?;
    Some(std::array::from_fn(|k| x[k]))
}

/// A null vector of `J - lambda I` by two steps of inverse iteration with a shift next to
/// `lambda`, scaled so that its largest component is 1.
fn null_vector(j: &DMatrix<C>, lambda: C) -> Option<[C; 4]> {
    let shift = lambda + C::new(1e-9 * lambda.norm(), 0.0);
    let lu = (j - DMatrix::<C>::identity(4, 4) * shift).lu();
    let mut x = DVector::from_element(4, C::new(1.0, 0.3));
    for _ in 0..3 {
        x = lu.solve(&x)?;
        let big = x
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))?;
        if !(big.norm() > 0.0 && big.norm().is_finite()) {
            return None;
        }
        x /= big;
    }
    Some(std::array::from_fn(|k| x[k]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn null_vector_of_a_rotation_block() {
        // J = [[a, -b], [b, a]] (+ a stable block): eigenvalue a + i b with eigenvector
        // (1, -i) up to scale.
        let mut m = DMatrix::<C>::zeros(4, 4);
        let (a, b) = (0.01, 2.0);
        m[(0, 0)] = C::new(a, 0.0);
        m[(0, 1)] = C::new(-b, 0.0);
        m[(1, 0)] = C::new(b, 0.0);
        m[(1, 1)] = C::new(a, 0.0);
        m[(2, 2)] = C::new(-1.0, 0.0);
        m[(3, 3)] = C::new(-3.0, 0.0);
        let v = null_vector(&m, C::new(a, b)).unwrap();
        let r = &m * DVector::from_column_slice(&v) - DVector::from_column_slice(&v) * C::new(a, b);
        assert!(r.norm() < 1e-12, "{r}");
        assert!(v[2].norm() < 1e-12 && v[3].norm() < 1e-12);
    }
}
