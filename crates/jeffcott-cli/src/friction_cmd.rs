//! `jeffcott friction`: the friction laws mu(v) of Eqs. (18)-(20) (Fig. 2), as
//! `friction.csv` (columns `v`, then one per law) and `friction.png` / `friction.svg`.

use crate::out_dir::prepare_plain;
use crate::output::write_atomic;
use crate::params_args::FrictionKind;
use crate::plot::{save_figure, Figure, Panel, Series};
use clap::Args;
use jeffcott::friction::{FrictionCurve, FrictionCurves, FrictionLaw};
use jeffcott::maps::GridAxis;
use jeffcott::options::FrictionCurveOptions;
use std::path::PathBuf;

/// Options of `jeffcott friction`.
#[derive(Args, Clone, Debug)]
#[command(allow_negative_numbers = true)]
pub struct FrictionArgs {
    /// Law to show [default: both, as Fig. 2]
    #[arg(long, value_enum)]
    pub friction: Option<FrictionKind>,
    /// Zero-speed coefficient mu_o
    #[arg(long = "mu-o", default_value_t = 0.1)]
    pub mu_o: f64,
    /// Cubic law: minimum coefficient mu_m
    #[arg(long = "mu-m", default_value_t = 0.05)]
    pub mu_m: f64,
    /// Cubic law: speed of the minimum v_m, m/s
    #[arg(long = "v-m", default_value_t = 0.1)]
    pub v_m: f64,
    /// Slip speeds v (m/s): N points from A to B inclusive
    #[arg(
        long,
        value_name = "A:B:N",
        default_value = "-0.25:0.25:501",
        allow_hyphen_values = true
    )]
    pub v: String,
    /// Regularise the sign with Eq. (20) and this delta_f (1/(m/s)); default: the exact
    /// sign (0 at v = 0, the middle of the set-valued interval)
    #[arg(long = "delta-f")]
    pub delta_f: Option<f64>,
    /// Output directory
    #[arg(long)]
    pub out: PathBuf,
    /// Skip the pictures
    #[arg(long = "no-plots")]
    pub no_plots: bool,
    /// Write over an existing, non-empty output directory (its friction outputs are replaced)
    #[arg(long)]
    pub force: bool,
}

/// Parse and validate the options (no files touched): Fig. 2's curves
/// ([`jeffcott::options::FrictionCurveOptions::curves`], which the Python package calls too).
pub fn prepare(a: &FrictionArgs) -> Result<FrictionCurves, String> {
    let axis = GridAxis::parse(&a.v)
        .and_then(|x| x.linear_only("--v"))
        .map_err(|e| format!("invalid --v: {e}"))?;
    let opts = FrictionCurveOptions {
        friction: a.friction.map(|k| match k {
            FrictionKind::Coulomb => jeffcott::options::FrictionKind::Coulomb,
            FrictionKind::Cubic => jeffcott::options::FrictionKind::Cubic,
        }),
        mu_o: Some(a.mu_o),
        mu_m: Some(a.mu_m),
        v_m: Some(a.v_m),
        delta_f: a.delta_f,
    };
    opts.curves(axis.values())
}

/// Run `jeffcott friction`.
pub fn run(a: &FrictionArgs) -> Result<(), String> {
    let curves = prepare(a)?;
    let v = &curves.v;
    prepare_plain(&a.out, a.force, &["friction.csv"], &["friction"])?;
    let mut header = vec!["v"];
    header.extend(curves.laws.iter().map(|l| l.name));
    let rows = (0..v.len()).map(|k| {
        let mut r = vec![v[k]];
        r.extend(curves.laws.iter().map(|c| c.mu[k]));
        r
    });
    let bytes = crate::output::csv_bytes(&header, rows)?;
    write_atomic(&a.out.join("friction.csv"), &bytes)?;
    if !a.no_plots {
        let mut panel = Panel::new(
            "Friction coefficient (Fig. 2)",
            "relative speed v (m/s)",
            "μ (non-dimensional)",
        );
        // Both laws jump from -mu_o to mu_o at v = 0: Coulomb's is drawn last and dashed
        // over the cubic curve, so both jumps show.
        for FrictionCurve { name, law, mu: c } in curves.laws.iter().rev() {
            let series = match law {
                FrictionLaw::Coulomb { mu_o } => {
                    Series::dashed(format!("{name}, μ₀ = {mu_o}"), v.clone(), c.clone())
                        .color(crate::plot::PALETTE[0])
                }
                FrictionLaw::Cubic { mu_o, mu_m, v_m } => Series::line(
                    format!("{name}, μ₀ = {mu_o}, v_m = {v_m} m/s, μ_m = {mu_m}"),
                    v.clone(),
                    c.clone(),
                )
                .color(crate::plot::PALETTE[1]),
            };
            panel.series.push(series);
        }
        let fig = Figure {
            panels: vec![panel],
            size: (1000, 700),
            ..Figure::default()
        };
        save_figure(&fig, &a.out.join("friction")).map_err(|e| e.to_string())?;
    }
    eprintln!(
        "jeffcott friction: {} at {} speeds from {} to {} m/s -> {}",
        header[1..].join(" and "),
        v.len(),
        v.first().copied().unwrap_or(f64::NAN),
        v.last().copied().unwrap_or(f64::NAN),
        a.out.display()
    );
    Ok(())
}
