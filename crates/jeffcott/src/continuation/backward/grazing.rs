//! The pure-slip backward-whirl cycle on one slip field, and its grazing of the switching
//! surface `v_rel = 0`: the grazing-sliding bifurcation (`GS`) where a stick-slip cycle's
//! stick interval vanishes (di Bernardo, Budd, Champneys & Kowalczyk, *Piecewise-smooth
//! Dynamical Systems*, Sect. 8.5; Leine & Nijmeijer, Sect. 7).
//!
//! Near `GS` the stick-slip cycle sticks for a time of the order of the square root of the
//! distance to the bifurcation, and its shooting map is not smooth there: the stick entry's
//! saltation matrix divides by `d v_rel/dtau`, which vanishes at the grazing. The slip
//! cycle is smooth through it: it is a cycle of one slip field `f_s` (`s = +-1`, `mu = s
//! mu_o - mu_1 v + mu_3 v^3`), integrated here without switching (on the side where it dips
//! below `v_rel = 0` it is not an orbit of the Filippov system: a *virtual* cycle). The
//! grazing-sliding condition is one smooth equation on that cycle,
//!
//! ```text
//! g = min_t s v_rel(t) = 0,
//! ```
//!
//! the minimum an interior one located as an event (`d(s v_rel)/dtau` rising through 0), so
//! `dg/dz0 = grad v_rel^T Phi(t*)` and `dg/dT = 0` (envelope theorem). At the grazing point
//! `d v_rel/dtau = 0` with `mu = s mu_o`: the slip field there is the stick field, so the
//! friction rolling needs there is exactly `s mu_o` (`mu_needed / (s mu_o) = 1`, checked by the
//! tests): the grazing is at the boundary of the sliding region, as grazing-sliding is.
//!
//! **The sliding side's limit.** As the stick interval shrinks to 0, the stick-slip cycle's
//! monodromy tends to `Phi(T, t*) S0 Phi(t*, 0)` of the grazing slip cycle, with
//! `S0 = I - w grad v_rel^T / (grad v_rel . w)`, `w = d f_s / d mu` at the grazing point: the
//! stick entry's saltation `I + (f_stick - f_s) grad v_rel^T / (grad v_rel . f_s)` at a
//! state where `|mu_needed|` tends to `mu_o` (both `f_stick - f_s` and `grad v_rel . f_s` are
//! proportional to `s mu_o - mu_needed` to first order), and the vanishing stick segment and
//! its exit (`S = I`) add nothing. [`GrazingInfo::rho_sliding`] is the largest multiplier of
//! that limit (through the section map, as [`super::curves::section_rho`]); where it passes 1
//! the fold of the stick-slip cycle reaches `GS` (a codim-2 point), and where it is below 1
//! and the slip cycle's own `rho_slip` above (the determinants `det(I - A)` of the two sides
//! of opposite sign, Feigin's rule) the stable stick-slip cycle and the unstable slip cycle
//! meet at `GS` and end together: a non-smooth fold, the boundary of the attracting
//! stick-slip cycle.

use crate::continuation::periodic::field::RigidField;
use crate::continuation::periodic::floquet::{floquet, Floquet};
use crate::continuation::periodic::orbit::OrbitOptions;
use crate::continuation::periodic::rigid::CycleParam;
use crate::continuation::periodic::shooting::{FlowMap, PeriodicFlow, Shooting};
use crate::continuation::periodic::variational::{augmented_start, Augmented, SmoothField};
use crate::continuation::{ContinuationError, ContinuationProblem};
use crate::ode::{dop853::Dop853, integrate, Direction, Event, OdeSystem, OutputTimes};
use crate::params::Params;
use crate::stick_slip::Mode;
use serde::Serialize;
use std::f64::consts::TAU;

/// One slip mode's field for the variational equations.
struct SlipField<'a> {
    field: &'a RigidField,
    mode: Mode,
}

impl SmoothField for SlipField<'_> {
    fn dim(&self) -> usize {
        4
    }
    #[inline]
    fn eval(&self, _t: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) {
        self.field.jacobian(self.mode, z, f, jac);
    }
}

/// One slip mode's field, values only.
struct SlipValue<'a> {
    field: &'a RigidField,
    mode: Mode,
}

impl OdeSystem for SlipValue<'_> {
    fn dim(&self) -> usize {
        4
    }
    #[inline]
    fn rhs(&self, _t: f64, z: &[f64], dz: &mut [f64]) {
        dz.copy_from_slice(&self.field.value(self.mode, z).0);
    }
}

/// The smallest `s v_rel` over a slip orbit: where, and `Phi` there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VrelMin {
    /// `min s v_rel`.
    pub value: f64,
    /// Time of the minimum.
    pub t: f64,
    /// State there.
    pub z: [f64; 4],
    /// `dz(t)/dz0` there (row-major), when the run was variational.
    pub phi: Option<[f64; 16]>,
    /// Whether it is an interior minimum (a located event, below both ends).
    pub interior: bool,
}

/// One slip orbit over `[0, t1]`.
#[derive(Clone, Debug)]
pub struct SlipOrbit {
    /// `z(t1)`.
    pub z: [f64; 4],
    /// `dz(t1)/dz0`, when asked for.
    pub phi: Option<[f64; 16]>,
    /// The field at `z(t1)`.
    pub f: [f64; 4],
    /// The smallest `s v_rel`.
    pub v_min: VrelMin,
    /// Smallest `F_n` (interior minima located, ends included).
    pub f_n_min: f64,
}

/// Integrate the slip field `mode` (never switching) from `z0` over `[0, t1]`, locating the
/// minima of `s v_rel` and of `F_n` as events (`h_max` of `opts` bounds the step so that no
/// two extrema fall in one step).
pub fn slip_orbit(
    field: &RigidField,
    mode: Mode,
    z0: &[f64; 4],
    t1: f64,
    variational: bool,
    opts: &OrbitOptions,
) -> Result<SlipOrbit, String> {
    if !(t1 > 0.0 && t1.is_finite() && t1 <= opts.max_time) {
        return Err(format!(
            "the integration time must be in (0, {:e}], got {t1}",
            opts.max_time
        ));
    }
    if mode == Mode::Stick {
        return Err("a slip orbit needs a slip mode".into());
    }
    let s = if mode == Mode::SlipNegative {
        -1.0
    } else {
        1.0
    };
    let g = field.grad_v_rel();
    let rate = move |x: &[f64]| {
        let f = field.value(mode, x).0;
        s * (0..4).map(|i| g[i] * f[i]).sum::<f64>()
    };
    let events = [
        Event::new("v_rel-min", Direction::Rising, move |_, x: &[f64]| rate(x)),
        Event::new("f_n-min", Direction::Rising, move |_, x: &[f64]| {
            field.f_n_rate(mode, x)
        }),
    ];
    let x0 = if variational {
        augmented_start(z0)
    } else {
        z0.to_vec()
    };
    let sol = if variational {
        integrate(
            &mut Dop853::new(),
            &Augmented {
                field: &SlipField { field, mode },
            },
            0.0,
            &x0,
            t1,
            &opts.ode,
            &OutputTimes::None,
            &events,
        )
    } else {
        integrate(
            &mut Dop853::new(),
            &SlipValue { field, mode },
            0.0,
            &x0,
            t1,
            &opts.ode,
            &OutputTimes::None,
            &events,
        )
    }
    .map_err(|e| format!("slip orbit integration failed: {e}"))?;
    let zf = [
        sol.y_final[0],
        sol.y_final[1],
        sol.y_final[2],
        sol.y_final[3],
    ];
    let sv = |z: &[f64]| s * field.v_rel(z);
    let mut v_min = VrelMin {
        value: sv(z0),
        t: 0.0,
        z: *z0,
        phi: None,
        interior: false,
    };
    if sv(&zf) < v_min.value {
        v_min = VrelMin {
            value: sv(&zf),
            t: sol.t_final,
            z: zf,
            phi: None,
            interior: false,
        };
    }
    let mut f_n_min = field.value(mode, z0).1.min(field.value(mode, &zf).1);
    for ev in &sol.events {
        let z = [ev.y[0], ev.y[1], ev.y[2], ev.y[3]];
        match ev.index {
            0 if sv(&z) < v_min.value => {
                v_min = VrelMin {
                    value: sv(&z),
                    t: ev.t,
                    z,
                    phi: (ev.y.len() >= 20).then(|| {
                        let mut p = [0.0; 16];
                        p.copy_from_slice(&ev.y[4..20]);
                        p
                    }),
                    interior: true,
                };
            }
            1 => f_n_min = f_n_min.min(field.value(mode, &z).1),
            _ => {}
        }
    }
    let phi = variational.then(|| {
        let mut p = [0.0; 16];
        p.copy_from_slice(&sol.y_final[4..20]);
        p
    });
    Ok(SlipOrbit {
        z: zf,
        phi,
        f: field.value(mode, &zf).0,
        v_min,
        f_n_min,
    })
}

/// The pure-slip backward-whirl cycles of one slip field in one parameter, as a
/// [`PeriodicFlow`] (section `psi = 0`, closing after `2 pi q`).
#[derive(Clone, Debug)]
pub struct SlipCycles {
    /// The other parameters.
    pub base: Params,
    /// Which one varies.
    pub param: CycleParam,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
    /// Turns `q` of the drive phase per period.
    pub turns: usize,
    /// The slip mode (`SlipPositive` or `SlipNegative`).
    pub mode: Mode,
}

impl SlipCycles {
    /// The mode fields at parameter value `p`.
    pub fn field(&self, p: f64) -> Result<RigidField, ContinuationError> {
        self.param.field(&self.base, p)
    }

    /// One period of the slip field from `z0` at `p`.
    pub fn orbit(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<SlipOrbit, ContinuationError> {
        let field = self.field(p)?;
        slip_orbit(
            &field,
            self.mode,
            &[z0[0], z0[1], z0[2], z0[3]],
            t,
            variational,
            &self.opts,
        )
        .map_err(ContinuationError::Solver)
    }
}

impl PeriodicFlow for SlipCycles {
    fn dim(&self) -> usize {
        4
    }
    fn flow(
        &self,
        p: f64,
        z0: &[f64],
        t: f64,
        variational: bool,
    ) -> Result<FlowMap, ContinuationError> {
        let o = self.orbit(p, z0, t, variational)?;
        Ok(super::shooting::unwound_flow(o.z, o.phi, o.f, self.turns))
    }
    fn phase(&self, _p: f64, z0: &[f64]) -> (f64, Vec<f64>) {
        (z0[0], vec![1.0, 0.0, 0.0, 0.0])
    }
}

/// What a slip cycle reports about its grazing and both sides' stability.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GrazingInfo {
    /// Period.
    pub period: f64,
    /// `min s v_rel` over the cycle (0 at `GS`; negative: a virtual cycle).
    pub v_rel_min: f64,
    /// Time of that minimum.
    pub t_min: f64,
    /// `mu_needed / (s mu_o)` of the stick field at the minimum (1 at `GS`).
    pub mu_ratio_at_min: f64,
    /// Smallest `F_n` over the cycle.
    pub f_n_min: f64,
    /// The slip cycle's Floquet multipliers.
    pub floquet: Floquet,
    /// Largest modulus of the slip cycle's section-map multipliers.
    pub rho_slip: f64,
    /// Largest modulus of the multipliers of the sliding side's limit (module doc).
    pub rho_sliding: f64,
    /// The sliding side's limit's two non-trivial multipliers `[re, im]` (its section map
    /// has two more, 0: the orbit's direction and the one the stick entry removes).
    pub sliding_multipliers: Vec<(f64, f64)>,
}

impl GrazingInfo {
    /// `prod (x - lambda_i)` over the sliding side's limit's two non-trivial multipliers
    /// (real: a complex pair gives `|x - lambda|^2 > 0`): changes sign where one passes `x`
    /// (`x = 1`: the stick-slip cycle's fold meets the grazing; `x = -1`: its period
    /// doubling).
    pub fn sliding_test(&self, x: f64) -> f64 {
        let (mut re, mut im) = (1.0, 0.0);
        for &(a, b) in &self.sliding_multipliers {
            let (c, d) = (x - a, -b);
            (re, im) = (re * c - im * d, re * d + im * c);
        }
        re
    }
}

/// The eigenvalues of the section map's Jacobian `(I - f e_psi^T / f_psi) M`, by
/// decreasing modulus (the trivial multiplier replaced by 0).
fn section_multipliers(m: &[f64; 16], f: &[f64; 4]) -> Result<Vec<(f64, f64)>, ContinuationError> {
    if f[0].abs() < 1e-300 {
        return Err(ContinuationError::Singular);
    }
    let mut s = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            s[i * 4 + j] = m[i * 4 + j] - f[i] / f[0] * m[j];
        }
    }
    Ok(floquet(&s, 4, false).multipliers)
}

/// The largest modulus of [`section_multipliers`].
fn rho_of(v: &[(f64, f64)]) -> f64 {
    v.first().map_or(f64::NAN, |(re, im)| re.hypot(*im))
}

/// `d f_s / d mu` at `z` (the slip field's derivative in its friction coefficient at fixed
/// state; at `v_rel = 0` `mu = s mu_o`, so a central difference in `mu_o`).
fn d_field_d_mu(cycles: &SlipCycles, p: f64, z: &[f64]) -> Result<[f64; 4], ContinuationError> {
    let prm = cycles.param.set(&cycles.base, p);
    let mu = prm.mu_o();
    let h = 1e-6 * mu.max(1e-3);
    let at = |m: f64| -> Result<[f64; 4], ContinuationError> {
        let f = RigidField::new(CycleParam::MuO.set(&prm, m))
            .map_err(|e| ContinuationError::Domain(e.to_string()))?;
        Ok(f.value(cycles.mode, z).0)
    };
    let (a, b) = (at(mu + h)?, at(mu - h)?);
    let s = if cycles.mode == Mode::SlipNegative {
        -1.0
    } else {
        1.0
    };
    // d/d mu_o = s d/d mu at v = 0.
    Ok([0, 1, 2, 3].map(|i| s * (a[i] - b[i]) / (2.0 * h)))
}

/// The slip cycle's numbers at `u = (z0, T)`, parameter `p` (one variational orbit, and a
/// second one from the minimum of `s v_rel` for the sliding side's limit).
pub fn grazing_info(
    cycles: &SlipCycles,
    u: &[f64],
    p: f64,
) -> Result<GrazingInfo, ContinuationError> {
    let o = cycles.orbit(p, &u[..4], u[4], true)?;
    let m = o.phi.ok_or(ContinuationError::Singular)?;
    let field = cycles.field(p)?;
    let vm = o.v_min;
    let s = if cycles.mode == Mode::SlipNegative {
        -1.0
    } else {
        1.0
    };
    let mu_ratio_at_min = field.value(Mode::Stick, &vm.z).2 / (s * field.params().mu_o());
    // Phi(T, t*) = M Phi(t*, 0)^-1; the limit M_ss = Phi(T, t*) S0 Phi(t*, 0).
    let sliding = match (vm.interior, vm.phi) {
        (true, Some(pt)) => {
            let w = d_field_d_mu(cycles, p, &vm.z)?;
            let g = field.grad_v_rel();
            let gw: f64 = (0..4).map(|i| g[i] * w[i]).sum();
            // M_ss = M - Phi(T,t*) w g^T Phi(t*,0) / (g.w) = M - (M Phi(t*)^-1 w) (g^T Phi(t*)) / (g.w).
            let a = crate::stability::solve_dense(&pt, &w, 4).ok_or(ContinuationError::Singular)?;
            let ma: Vec<f64> = (0..4)
                .map(|i| (0..4).map(|k| m[i * 4 + k] * a[k]).sum())
                .collect();
            let gp: Vec<f64> = (0..4)
                .map(|j| (0..4).map(|k| g[k] * pt[k * 4 + j]).sum())
                .collect();
            let mut mss = m;
            for i in 0..4 {
                for j in 0..4 {
                    mss[i * 4 + j] -= ma[i] * gp[j] / gw;
                }
            }
            section_multipliers(&mss, &o.f)?
        }
        _ => Vec::new(),
    };
    Ok(GrazingInfo {
        period: u[4],
        v_rel_min: vm.value,
        t_min: vm.t,
        mu_ratio_at_min,
        f_n_min: o.f_n_min,
        floquet: floquet(&m, 4, true),
        rho_slip: rho_of(&section_multipliers(&m, &o.f)?),
        rho_sliding: rho_of(&sliding),
        sliding_multipliers: sliding.into_iter().take(2).collect(),
    })
}

/// The grazing-sliding curve's defining system: unknowns `u = [z0 (4), T, mu_o]`,
/// parameter `p = Omega`; the slip cycle's shooting residual and phase condition
/// ([`SlipCycles`]) and `g = min s v_rel = 0` (module doc).
#[derive(Clone, Debug)]
pub struct GrazingProblem {
    /// The parameters (`Omega`, `mu_o` replaced by `p`, `u[5]`).
    pub base: Params,
    /// Turns of the drive phase per period.
    pub turns: usize,
    /// The slip mode.
    pub mode: Mode,
    /// Orbit integration settings.
    pub opts: OrbitOptions,
}

impl GrazingProblem {
    /// The slip cycles at `mu_o`, parameter `Omega`.
    pub fn cycles(&self, mu_o: f64) -> Result<SlipCycles, ContinuationError> {
        Ok(SlipCycles {
            base: CycleParam::at_mu_o(&self.base, mu_o)?,
            param: CycleParam::Omega,
            opts: self.opts.clone(),
            turns: self.turns,
            mode: self.mode,
        })
    }

    /// The residual (6) from one orbit at `(u, p)`; the orbit is variational if asked.
    fn residual_orbit(
        &self,
        u: &[f64],
        p: f64,
        variational: bool,
        out: &mut [f64],
    ) -> Result<SlipOrbit, ContinuationError> {
        let t = u[4];
        if !(t > 0.0 && t.is_finite()) {
            return Err(ContinuationError::Domain(format!(
                "the period must be positive and finite, got {t}"
            )));
        }
        let c = self.cycles(u[5])?;
        let o = c.orbit(p, &u[..4], t, variational)?;
        for i in 0..4 {
            out[i] = o.z[i] - u[i];
        }
        out[0] -= TAU * self.turns as f64;
        out[4] = u[0];
        out[5] = o.v_min.value;
        Ok(o)
    }

    /// The slip cycle's numbers at `u`, `Omega = p`.
    pub fn info(&self, u: &[f64], p: f64) -> Result<GrazingInfo, ContinuationError> {
        grazing_info(&self.cycles(u[5])?, &u[..5], p)
    }
}

impl ContinuationProblem for GrazingProblem {
    fn dim(&self) -> usize {
        6
    }

    fn residual(&self, u: &[f64], p: f64, out: &mut [f64]) -> Result<(), ContinuationError> {
        self.residual_orbit(u, p, false, out).map(|_| ())
    }

    /// One variational orbit: the shooting rows in `(z0, T)` (`[M - I, f(T)]`, `e_psi`)
    /// and the row of `g` in `z0` (`grad v_rel^T Phi(t*)`, 0 in `T`: the minimum is an
    /// interior one); the columns of `mu_o` and `Omega` by central differences of the
    /// whole residual (steps `eps^(1/3) max(|x|, 1)`, four orbits without the variational
    /// equations).
    fn jacobian(
        &self,
        u: &[f64],
        p: f64,
        ju: &mut [f64],
        jp: &mut [f64],
    ) -> Result<(), ContinuationError> {
        let mut r = [0.0; 6];
        let o = self.residual_orbit(u, p, true, &mut r)?;
        let phi = o.phi.ok_or(ContinuationError::Singular)?;
        ju.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..4 {
            for j in 0..4 {
                ju[i * 6 + j] = phi[i * 4 + j] - if i == j { 1.0 } else { 0.0 };
            }
            ju[i * 6 + 4] = o.f[i];
        }
        ju[24] = 1.0;
        let vm = o.v_min;
        let pt = match (vm.interior, vm.phi) {
            (true, Some(pt)) => pt,
            _ => {
                return Err(ContinuationError::Domain(
                    "the smallest v_rel of the slip cycle is at the section, not an interior \
                     minimum"
                        .into(),
                ))
            }
        };
        let s = if self.mode == Mode::SlipNegative {
            -1.0
        } else {
            1.0
        };
        let g = self.cycles(u[5])?.field(p)?.grad_v_rel();
        for j in 0..4 {
            ju[30 + j] = s * (0..4).map(|k| g[k] * pt[k * 4 + j]).sum::<f64>();
        }
        ju[34] = 0.0;
        let h = f64::EPSILON.cbrt() * u[5].abs().max(1.0);
        let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
        let mut x = u.to_vec();
        x[5] = u[5] + h;
        self.residual(&x, p, &mut a)?;
        x[5] = u[5] - h;
        self.residual(&x, p, &mut b)?;
        for i in 0..6 {
            ju[i * 6 + 5] = (a[i] - b[i]) / (2.0 * h);
        }
        let h = f64::EPSILON.cbrt() * p.abs().max(1.0);
        self.residual(u, p + h, &mut a)?;
        self.residual(u, p - h, &mut b)?;
        for i in 0..6 {
            jp[i] = (a[i] - b[i]) / (2.0 * h);
        }
        Ok(())
    }
}

/// The slip cycles' shooting problem at fixed `mu_o` in `Omega` (for the branch's pure-slip
/// stretch and tests).
pub fn slip_shooting(
    base: &Params,
    param: CycleParam,
    turns: usize,
    mode: Mode,
) -> Shooting<SlipCycles> {
    Shooting(SlipCycles {
        base: *base,
        param,
        opts: OrbitOptions::default(),
        turns,
        mode,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(m: Vec<(f64, f64)>) -> GrazingInfo {
        GrazingInfo {
            period: 1.0,
            v_rel_min: 0.0,
            t_min: 0.5,
            mu_ratio_at_min: 1.0,
            f_n_min: 1.0,
            floquet: floquet(&[1.0, 0.0, 0.0, 1.0], 2, false),
            rho_slip: 0.0,
            rho_sliding: 0.0,
            sliding_multipliers: m,
        }
    }

    /// `prod (x - lambda_i)` in closed form: two real multipliers, and a complex pair
    /// (`|x - lambda|^2`, positive whatever its modulus).
    #[test]
    fn sliding_test_is_the_product_over_the_two_multipliers() {
        let r = info(vec![(0.5, 0.0), (-2.0, 0.0)]);
        assert!((r.sliding_test(1.0) - 0.5 * 3.0).abs() < 1e-15);
        assert!((r.sliding_test(-1.0) - (-1.5 * 1.0)).abs() < 1e-15);
        let c = info(vec![(-0.9, 0.6), (-0.9, -0.6)]);
        assert!((c.sliding_test(1.0) - (1.9f64.powi(2) + 0.36)).abs() < 1e-14);
        assert!((c.sliding_test(-1.0) - (0.01 + 0.36)).abs() < 1e-14);
    }
}
