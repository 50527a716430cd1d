//! Front-end settings: the parameters and settings as a front end gives them (every one
//! optional, named as the command line's options), merged over the defaults and validated
//! here, once, for every front end (the command line and the Python package). The error
//! messages name the command line's options (`--mu-m`, `--stick-tol`), which are also the
//! Python keywords with `-` read as `_`.

use crate::continuation::codim2::ParamBox;
use crate::continuation::Settings;
use crate::dynamics::backward::BackwardSettings;
use crate::dynamics::basins::BasinSettings;
use crate::dynamics::{PoincareSection, SteadySettings};
use crate::friction::{Friction, FrictionLaw, SignModel};
use crate::maps::MapBase;
use crate::ode::Method;
use crate::params::{Dimensional, Params, PAPER_DELTA_F};
use crate::simulate::{validate, MethodChoice, ModelKind, SimulationSpec};

/// The friction law's family (`--friction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrictionKind {
    /// Eq. (18).
    Coulomb,
    /// Eq. (19).
    Cubic,
}

/// The treatment of the set-valued sign (`--friction-mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrictionMode {
    /// Exact set-valued friction (event-driven stick-slip).
    Exact,
    /// Eq. (20) with `delta_f`.
    Regularised,
}

/// Fig. 2's slip speeds, `jeffcott friction`'s default `--v -0.25:0.25:501` (m/s).
pub fn default_slip_speeds() -> Vec<f64> {
    crate::maps::GridAxis::new(-0.25, 0.25, 501)
        .expect("a valid axis")
        .values()
}

/// The options of Fig. 2's friction curves (`jeffcott friction`), each optional: `friction`
/// one law (default both), `mu_o` (default 0.1), the cubic law's `mu_m` (0.05) and `v_m`
/// (0.1 m/s), `delta_f` the regularisation of Eq. (20) (default: the exact sign).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrictionCurveOptions {
    pub friction: Option<FrictionKind>,
    pub mu_o: Option<f64>,
    pub mu_m: Option<f64>,
    pub v_m: Option<f64>,
    pub delta_f: Option<f64>,
}

impl FrictionCurveOptions {
    /// The checked laws evaluated at the slip speeds `v` (m/s; finite, at least one); the
    /// errors name the command line's options.
    pub fn curves(&self, v: Vec<f64>) -> Result<crate::friction::FrictionCurves, String> {
        if v.is_empty() {
            return Err("invalid --v: no slip speeds given".into());
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(format!(
                "invalid --v: every slip speed must be finite, got {x}"
            ));
        }
        let sign = match self.delta_f {
            None => SignModel::Exact,
            Some(d) if d > 0.0 && d.is_finite() => SignModel::Regularised { delta_f: d },
            Some(d) => return Err(format!("invalid --delta-f {d}: must be finite and > 0")),
        };
        let mu_o = self.mu_o.unwrap_or(0.1);
        if !(mu_o.is_finite() && mu_o >= 0.0) {
            return Err(format!("invalid --mu-o {mu_o}: must be >= 0"));
        }
        let mut laws: Vec<(&'static str, FrictionLaw)> = Vec::new();
        if self.friction != Some(FrictionKind::Cubic) {
            laws.push(("coulomb", FrictionLaw::Coulomb { mu_o }));
        }
        if self.friction != Some(FrictionKind::Coulomb) {
            let (mu_m, v_m) = (self.mu_m.unwrap_or(0.05), self.v_m.unwrap_or(0.1));
            if !(v_m.is_finite() && v_m > 0.0) {
                return Err(format!("invalid --v-m {v_m}: must be > 0 (m/s)"));
            }
            if !(mu_m.is_finite() && (0.0..=mu_o).contains(&mu_m)) {
                return Err(format!(
                    "invalid --mu-m {mu_m}: must be in [0, mu_o] = [0, {mu_o}]"
                ));
            }
            laws.push(("cubic", FrictionLaw::Cubic { mu_o, mu_m, v_m }));
        }
        Ok(crate::friction::FrictionCurves::new(v, &laws, sign))
    }
}

/// The model's parameters as options: unset ones keep the defaults ([`Params::default`],
/// or `dimensional` converted to groups when it is given).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParamOptions {
    pub omega: Option<f64>,
    pub friction: Option<FrictionKind>,
    pub mu_o: Option<f64>,
    pub mu_m: Option<f64>,
    pub v_m: Option<f64>,
    pub friction_mode: Option<FrictionMode>,
    pub delta_f: Option<f64>,
    pub zeta_b: Option<f64>,
    pub zeta_t: Option<f64>,
    pub r: Option<f64>,
    pub m_b: Option<f64>,
    pub m_t: Option<f64>,
    pub m_f: Option<f64>,
    pub r_over_delta: Option<f64>,
    pub kappa: Option<f64>,
    pub v_scale: Option<f64>,
    /// Table 1's dimensional set, the base the group options override.
    pub dimensional: Option<Dimensional>,
}

impl ParamOptions {
    /// Every option of `self`, and `lower`'s where `self` leaves one unset.
    pub fn over(&self, lower: &ParamOptions) -> ParamOptions {
        macro_rules! or {
            ($($f:ident),*) => { ParamOptions { $($f: self.$f.or(lower.$f)),* } };
        }
        or!(
            omega,
            friction,
            mu_o,
            mu_m,
            v_m,
            friction_mode,
            delta_f,
            zeta_b,
            zeta_t,
            r,
            m_b,
            m_t,
            m_f,
            r_over_delta,
            kappa,
            v_scale,
            dimensional
        )
    }

    /// The parameters, validated ([`Params::validate`]); the error says which option is
    /// wrong and why.
    pub fn build(&self) -> Result<Params, String> {
        let mut p = Params::default();
        if let Some(dim) = &self.dimensional {
            p = dim
                .to_params(p.friction)
                .map_err(|e| format!("[dimensional] {e}"))?;
        }
        macro_rules! set {
            ($($f:ident),*) => { $(if let Some(v) = self.$f { p.$f = v; })* };
        }
        set!(
            omega,
            zeta_b,
            zeta_t,
            r,
            m_b,
            m_t,
            m_f,
            r_over_delta,
            kappa,
            v_scale
        );
        // The library's default law is Coulomb (Params::default).
        let mu_o = self.mu_o.unwrap_or(p.mu_o());
        let law = match self.friction.unwrap_or(FrictionKind::Coulomb) {
            FrictionKind::Coulomb => {
                for (name, v) in [("mu-m", self.mu_m), ("v-m", self.v_m)] {
                    if v.is_some() {
                        return Err(format!(
                            "--{name} applies to the cubic law only (given with --friction coulomb)"
                        ));
                    }
                }
                FrictionLaw::Coulomb { mu_o }
            }
            FrictionKind::Cubic => FrictionLaw::Cubic {
                mu_o,
                mu_m: self.mu_m.unwrap_or(mu_o / Params::DEFAULT_MU_RATIO),
                v_m: self.v_m.unwrap_or(Params::DEFAULT_V_M),
            },
        };
        let sign = match (self.friction_mode, self.delta_f) {
            (Some(FrictionMode::Exact), Some(_)) => {
                return Err(
                    "--delta-f applies to --friction-mode regularised only (given with \
                            --friction-mode exact)"
                        .into(),
                )
            }
            // No mode and no delta_f: the library's default sign (exact).
            (None, None) => Params::default().friction.sign,
            (Some(FrictionMode::Exact), None) => SignModel::Exact,
            (Some(FrictionMode::Regularised), d) | (None, d @ Some(_)) => SignModel::Regularised {
                delta_f: d.unwrap_or(PAPER_DELTA_F),
            },
        };
        p.friction = Friction { law, sign };
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }
}

/// The settings of one simulation as options (`jeffcott simulate`): unset ones keep
/// [`SimulationSpec::new`]'s, the transient following `t_end` (`t_end / 2`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SimulateOptions {
    pub model: Option<ModelKind>,
    pub state: Option<Vec<f64>>,
    pub t_end: Option<f64>,
    pub transient: Option<f64>,
    pub dt: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub method: Option<MethodChoice>,
    pub stick_tol: Option<f64>,
    /// `--taylor-order` (with `--method taylor`).
    pub taylor_order: Option<usize>,
    pub params: ParamOptions,
}

impl SimulateOptions {
    /// The simulation, validated ([`crate::simulate::validate`]).
    pub fn spec(&self) -> Result<SimulationSpec, String> {
        let params = self.params.build()?;
        let model = self.model.unwrap_or(ModelKind::Full);
        let state = self.state.clone().unwrap_or_else(|| model.default_state());
        let mut spec = SimulationSpec::new(model, params, state);
        if let Some(t) = self.t_end {
            spec.t_end = t;
            spec.transient = SimulationSpec::default_transient(t);
        }
        spec.transient = self.transient.unwrap_or(spec.transient);
        spec.output_dt = self.dt.unwrap_or(spec.output_dt);
        spec.rtol = self.rtol.unwrap_or(spec.rtol);
        spec.atol = self.atol.unwrap_or(spec.atol);
        spec.stick_tol = self.stick_tol.unwrap_or(spec.stick_tol);
        spec.method = self.method.unwrap_or(spec.method);
        spec.taylor_order = self.taylor_order;
        validate(&spec).map_err(|e| e.to_string())?;
        Ok(spec)
    }
}

/// The steady-state detection as options (`--section`, `--method`, `--rtol`, ...).
/// `method: Some(MethodChoice::Auto)` keeps the settings' method.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SteadyOptions {
    pub section: Option<PoincareSection>,
    pub method: Option<MethodChoice>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub cycle_tol: Option<f64>,
    pub transient: Option<f64>,
    pub t_max: Option<f64>,
    pub max_period: Option<usize>,
    pub no_shooting: bool,
}

fn positive(name: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("invalid --{name} {v}: must be positive and finite"))
    }
}

/// The option name of a method.
pub fn method_name(m: MethodChoice) -> &'static str {
    match m {
        MethodChoice::Auto => "auto",
        MethodChoice::Dop853 => "dop853",
        MethodChoice::Rodas => "rodas",
        MethodChoice::Radau5 => "radau5",
        MethodChoice::Bdf => "bdf",
        MethodChoice::Taylor => "taylor",
    }
}

/// The option name of a section.
pub fn section_name(x: PoincareSection) -> &'static str {
    match x {
        PoincareSection::GammaHatMax => "gamma-hat-max",
        PoincareSection::ThetaMax => "theta-max",
        PoincareSection::DrivePhase => "drive-phase",
    }
}

/// `--method taylor` where it does not apply: the steady-state detection (cycles,
/// bifurcation sweeps, maps) integrates with DOP853 or a stiff method.
fn refuse_taylor(m: Option<MethodChoice>) -> Result<(), String> {
    if m == Some(MethodChoice::Taylor) {
        return Err(
            "--method taylor applies to simulate and basins (rigid model, exact \
                    friction) only; here use auto, dop853, rodas, radau5 or bdf"
                .into(),
        );
    }
    Ok(())
}

impl SteadyOptions {
    /// The options applied over `s`, validated.
    pub fn apply(&self, mut s: SteadySettings) -> Result<SteadySettings, String> {
        refuse_taylor(self.method)?;
        if let Some(x) = self.section {
            s.section = x;
        }
        if let Some(m) = self.method {
            s.method = match m {
                MethodChoice::Dop853 => Method::Dop853,
                MethodChoice::Rodas => Method::Rodas,
                MethodChoice::Radau5 => Method::Radau5,
                MethodChoice::Bdf => Method::Bdf,
                MethodChoice::Taylor | MethodChoice::Auto => s.method,
            };
        }
        if let Some(v) = self.rtol {
            s.rtol = positive("rtol", v)?;
        }
        if let Some(v) = self.atol {
            s.atol = positive("atol", v)?;
        }
        if let Some(v) = self.cycle_tol {
            s.tol = positive("cycle-tol", v)?;
        }
        if let Some(v) = self.transient {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("invalid --transient {v}: must be >= 0"));
            }
            s.transient = v;
        }
        if let Some(v) = self.t_max {
            s.t_max = positive("t-max", v)?;
        }
        if let Some(v) = self.max_period {
            if v == 0 {
                return Err("invalid --max-period 0: must be at least 1".into());
            }
            s.max_period = v;
        }
        if self.no_shooting {
            s.shooting = false;
        }
        Ok(s)
    }

    /// The backward-whirl settings (`jeffcott cycle`, `map backward-whirl`). With exact
    /// friction (`exact`) the cycle is computed by the event-driven stick-slip integrator,
    /// DOP853 per mode segment on the drive-phase section: the settings record that, and a
    /// method or section that asks for something else is refused rather than ignored.
    pub fn backward(
        &self,
        stick_tol: Option<f64>,
        samples: Option<usize>,
        exact: bool,
    ) -> Result<BackwardSettings, String> {
        let mut s = BackwardSettings::default();
        refuse_taylor(self.method)?;
        if exact {
            if let Some(m) = self
                .method
                .filter(|m| !matches!(m, MethodChoice::Auto | MethodChoice::Dop853))
            {
                return Err(format!(
                    "--method {} does not apply to exact friction, which integrates each stick \
                     or slip segment with DOP853 (use --friction-mode regularised for a stiff \
                     method)",
                    method_name(m)
                ));
            }
            if let Some(x) = self.section.filter(|x| *x != PoincareSection::DrivePhase) {
                return Err(format!(
                    "--section {} does not apply to exact friction, whose cycle is found on the \
                     drive-phase section (use --friction-mode regularised for another section)",
                    section_name(x)
                ));
            }
            s.steady.method = Method::Dop853;
        }
        s.steady = self.apply(s.steady)?;
        if let Some(v) = stick_tol {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("invalid --stick-tol {v}: must be positive"));
            }
            s.stick_tol = v;
        }
        if let Some(n) = samples {
            if n < 10 {
                return Err(format!("invalid --samples {n}: must be at least 10"));
            }
            s.samples_per_point = n;
        }
        Ok(s)
    }
}

/// The basins' settling rules and integration as options (`jeffcott basins`: `--t-max`,
/// `--window-periods`, `--confirm`, `--sig-tol`, `--strobe-tol`, `--rtol`, `--atol`,
/// `--stick-tol`, `--max-steps`, `--method`); unset ones keep [`BasinSettings::default`].
/// The checks that need the parameters (a window within `t_max`, the method with exact
/// friction) are [`crate::dynamics::basins::validate`]'s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BasinOptions {
    pub t_max: Option<f64>,
    pub window_periods: Option<usize>,
    pub confirm: Option<usize>,
    pub sig_tol: Option<f64>,
    pub strobe_tol: Option<f64>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub stick_tol: Option<f64>,
    pub max_steps: Option<u64>,
    pub method: Option<MethodChoice>,
}

impl BasinOptions {
    /// The settings, each given value checked (the message names the option and its range).
    pub fn settings(&self) -> Result<BasinSettings, String> {
        let mut s = BasinSettings::default();
        if let Some(v) = self.t_max {
            s.t_max = positive("t-max", v)?;
        }
        for (name, opt, min, slot) in [
            (
                "window-periods",
                self.window_periods,
                1,
                &mut s.window_periods,
            ),
            ("confirm", self.confirm, 2, &mut s.confirm),
        ] {
            if let Some(v) = opt {
                if v < min {
                    return Err(format!("invalid --{name} {v}: must be at least {min}"));
                }
                *slot = v;
            }
        }
        for (name, opt, slot) in [
            ("sig-tol", self.sig_tol, &mut s.sig_tol),
            ("strobe-tol", self.strobe_tol, &mut s.strobe_tol),
            ("rtol", self.rtol, &mut s.rtol),
        ] {
            if let Some(v) = opt {
                if !(v.is_finite() && v > 0.0 && v < 1.0) {
                    return Err(format!("invalid --{name} {v}: must be in (0, 1)"));
                }
                *slot = v;
            }
        }
        if let Some(v) = self.atol {
            s.atol = positive("atol", v)?;
        }
        if let Some(v) = self.stick_tol {
            s.stick_tol = positive("stick-tol", v)?;
        }
        if let Some(v) = self.max_steps {
            if v == 0 {
                return Err("invalid --max-steps 0: must be >= 1".into());
            }
            s.max_steps = v;
        }
        if let Some(m) = self.method {
            s.method = m;
        }
        Ok(s)
    }
}

/// The arclength engine's options of every continuation (`--ds`, `--ds-max`,
/// `--max-points`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContinuationOptions {
    pub ds: Option<f64>,
    pub ds_max: Option<f64>,
    pub max_points: Option<usize>,
}

impl ContinuationOptions {
    /// The engine settings of equilibrium branches and curves, checked.
    pub fn settings(&self) -> Result<Settings, String> {
        let mut s = Settings::default();
        if let Some(ds) = self.ds {
            if !(ds.is_finite() && ds > 0.0) {
                return Err(format!("invalid --ds {ds}: must be > 0"));
            }
            s.ds = ds;
        }
        if let Some(m) = self.ds_max {
            if !(m.is_finite() && m >= s.ds_min) {
                return Err(format!("invalid --ds-max {m}: must be >= {}", s.ds_min));
            }
            s.ds_max = m;
        }
        if let Some(n) = self.max_points {
            if n < 2 {
                return Err(format!("invalid --max-points {n}: must be >= 2"));
            }
            s.max_points = n;
        }
        Ok(s)
    }

    /// The settings for periodic orbits (branches and curves of cycles): `ds`, `ds_max`,
    /// `max_points` as given, else 0.02, 0.1, 400; Newton tolerances at least 1e-9 (the
    /// shooting residual cannot fall below the orbit integration's error, about 1e-10 at
    /// rtol 1e-11).
    pub fn cycle_settings(&self) -> Result<Settings, String> {
        let mut s = self.settings()?;
        if self.ds.is_none() {
            s.ds = 0.02;
        }
        if self.ds_max.is_none() {
            s.ds_max = 0.1;
        }
        if self.max_points.is_none() {
            s.max_points = 400;
        }
        s.newton_tol = s.newton_tol.max(1e-9);
        s.step_tol = s.step_tol.max(1e-9);
        Ok(s)
    }
}

/// Check the parameters at `(omega, mu_o)`: the error names the option and the range.
pub fn check_at(p: &Params, omega: f64, mu_o: f64, option: &str) -> Result<(), String> {
    MapBase::new(*p)
        .at(omega, mu_o)
        .validate()
        .map_err(|e| format!("{option}: {e}"))
}

/// The box of a curve in `(Omega, mu_o)` from its two ranges (either order), with the
/// start `from` inside it and the parameters valid at its corners.
pub fn curve_box(
    p: &Params,
    from: (f64, f64),
    omega: (f64, f64),
    mu_o: (f64, f64),
) -> Result<ParamBox, String> {
    let bounds = ParamBox {
        omega: (omega.0.min(omega.1), omega.0.max(omega.1)),
        mu_o: (mu_o.0.min(mu_o.1), mu_o.0.max(mu_o.1)),
    };
    if !(bounds.omega.0..=bounds.omega.1).contains(&from.0)
        || !(bounds.mu_o.0..=bounds.mu_o.1).contains(&from.1)
    {
        return Err(format!(
            "invalid --from {},{}: must lie in the box --omega {}:{} x --mu-o {}:{}",
            from.0, from.1, bounds.omega.0, bounds.omega.1, bounds.mu_o.0, bounds.mu_o.1
        ));
    }
    for w in [bounds.omega.0, bounds.omega.1] {
        for m in [bounds.mu_o.0, bounds.mu_o.1] {
            check_at(p, w, m, "--omega/--mu-o box")?;
        }
    }
    Ok(bounds)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_library_defaults() {
        assert_eq!(ParamOptions::default().build().unwrap(), Params::default());
    }

    #[test]
    fn delta_f_implies_regularised_and_conflicts_with_exact() {
        let o = ParamOptions {
            delta_f: Some(1e6),
            ..Default::default()
        };
        let p = o.build().unwrap();
        assert_eq!(p.friction.sign, SignModel::Regularised { delta_f: 1e6 });
        let bad = ParamOptions {
            friction_mode: Some(FrictionMode::Exact),
            ..o
        };
        assert!(bad.build().unwrap_err().contains("--delta-f"));
    }

    #[test]
    fn cubic_only_options_are_refused_with_coulomb() {
        let o = ParamOptions {
            mu_m: Some(0.3),
            ..Default::default()
        };
        assert!(o.build().unwrap_err().starts_with("--mu-m applies"));
    }

    #[test]
    fn over_prefers_the_upper_options() {
        let hi = ParamOptions {
            omega: Some(3.0),
            ..Default::default()
        };
        let lo = ParamOptions {
            omega: Some(1.0),
            mu_o: Some(0.2),
            ..Default::default()
        };
        let m = hi.over(&lo);
        assert_eq!((m.omega, m.mu_o), (Some(3.0), Some(0.2)));
    }

    #[test]
    fn exact_backward_settings_refuse_a_stiff_method() {
        let o = SteadyOptions {
            method: Some(MethodChoice::Rodas),
            ..Default::default()
        };
        assert!(o
            .backward(None, None, true)
            .unwrap_err()
            .contains("--method rodas"));
        assert!(o.backward(None, None, false).is_ok());
    }

    /// The basins' options: none given keeps the library's settings; a given value is
    /// applied; each value out of its range is refused naming the option and the range.
    #[test]
    fn basin_options_apply_and_refuse_by_name() {
        assert_eq!(
            BasinOptions::default().settings().unwrap(),
            BasinSettings::default()
        );
        let s = BasinOptions {
            confirm: Some(4),
            sig_tol: Some(1e-2),
            method: Some(MethodChoice::Rodas),
            ..BasinOptions::default()
        }
        .settings()
        .unwrap();
        assert_eq!(
            (s.confirm, s.sig_tol, s.method),
            (4, 1e-2, MethodChoice::Rodas)
        );
        let bad = [
            (
                BasinOptions {
                    t_max: Some(-1.0),
                    ..Default::default()
                },
                "--t-max -1: must be positive",
            ),
            (
                BasinOptions {
                    window_periods: Some(0),
                    ..Default::default()
                },
                "--window-periods 0: must be at least 1",
            ),
            (
                BasinOptions {
                    confirm: Some(1),
                    ..Default::default()
                },
                "--confirm 1: must be at least 2",
            ),
            (
                BasinOptions {
                    strobe_tol: Some(1.0),
                    ..Default::default()
                },
                "--strobe-tol 1: must be in (0, 1)",
            ),
            (
                BasinOptions {
                    rtol: Some(f64::NAN),
                    ..Default::default()
                },
                "--rtol NaN: must be in (0, 1)",
            ),
            (
                BasinOptions {
                    stick_tol: Some(0.0),
                    ..Default::default()
                },
                "--stick-tol 0: must be positive",
            ),
            (
                BasinOptions {
                    max_steps: Some(0),
                    ..Default::default()
                },
                "--max-steps 0: must be >= 1",
            ),
        ];
        for (o, msg) in bad {
            let e = o.settings().unwrap_err();
            assert!(e.contains(msg), "{e}");
        }
    }
}
