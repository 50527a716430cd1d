//! Publication-style figures for the command line: multi-panel line/point
//! plots and region maps, each written as both PNG and SVG.
//!
//! All text uses the DejaVu Sans font embedded in the binary (registered with
//! plotters' `ab_glyph` text backend), so figures render identically on a
//! machine without fontconfig or any system font.
//!
//! Drawing is written once, generically over [`DrawingBackend`], and run with
//! both the bitmap and the SVG backend.  Input is never trusted: NaN and
//! infinite values are skipped (lines break there), empty series and panels
//! draw empty axes, degenerate ranges are padded, and very long series are
//! thinned to what is visible at the output resolution (a point that falls
//! on the same output pixel as the previous kept point is dropped).
//!
//! What every picture is guaranteed:
//! - every axis states its unit: a non-empty axis label must end with the unit in
//!   parentheses ([`axis_label_has_unit`]), else nothing is written ([`PlotError::Invalid`]);
//! - titles fit the canvas: a line too wide is broken after ", ", ": ", "; " or between
//!   words, and a single word still too wide is set smaller ([`title_layout`]);
//! - a legend inside the axes goes in the corner that covers the least data, and beside the
//!   axes if every corner would cover some;
//! - circles (the clearance circle) are drawn last, over a white halo, so data never hide them.
//!
//! Region maps can have a logarithmic x axis ([`RegionMap::x_log`], ticks at 1, 2, (3,) 5
//! per decade) and a hatched layer over some cells ([`Hatch`]) that leaves the region
//! colours visible.

use std::collections::HashSet;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// The font family name under which the embedded DejaVu Sans is registered.
/// It is also the `font-family` written into SVG files.
pub const FONT_FAMILY: &str = "DejaVu Sans";

const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Colour-blind-safe default colours (Okabe & Ito, 2008), ordered so that the
/// first few are well distinguishable as lines on white.  Yellow comes last
/// because it is hard to see on a white background.
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (0, 158, 115),   // bluish green
    (204, 121, 167), // reddish purple
    (230, 159, 0),   // orange
    (86, 180, 233),  // sky blue
    (0, 0, 0),       // black
    (240, 228, 66),  // yellow
];

/// Largest accepted width or height of an output image, in pixels.
pub const MAX_DIMENSION: u32 = 16_384;

/// Errors from writing a figure.  Every variant names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The output directory could not be created.
    #[error("cannot create directory for {}: {source}", path.display())]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Drawing or encoding failed (including failing to write the file).
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The file that was being written.
        path: PathBuf,
        /// The cause reported by the drawing backend.
        message: String,
    },
    /// The input cannot be drawn (zero or huge image size, inconsistent region map).
    #[error("invalid figure for {}: {message}", path.display())]
    Invalid {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong with the input.
        message: String,
    },
    /// The embedded font could not be parsed (should never happen).
    #[error("the embedded {FONT_FAMILY} font could not be registered")]
    Font,
}

/// How a [`Series`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeriesStyle {
    /// Solid line of width 2, broken at non-finite values.
    #[default]
    Line,
    /// Dashed line of width 2, broken at non-finite values.
    Dashed,
    /// Filled circular markers.
    Points,
    /// Small open circles (thin outlines): a layer that lets the colours under it show,
    /// e.g. over a region map.
    Rings,
}

/// One data series of a panel or a curve over a region map.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend text; an empty label keeps the series out of the legend.
    pub label: String,
    /// Abscissae.  Only the first `min(x.len(), y.len())` pairs are used.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Line, dashed line or points.
    pub style: SeriesStyle,
    /// Colour; `None` picks the next colour of [`PALETTE`].
    pub color: Option<(u8, u8, u8)>,
}

impl Series {
    /// A solid line with a default colour.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::with_style(label, x, y, SeriesStyle::Line)
    }

    /// A dashed line with a default colour.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::with_style(label, x, y, SeriesStyle::Dashed)
    }

    /// Point markers with a default colour.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self::with_style(label, x, y, SeriesStyle::Points)
    }

    fn with_style(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: SeriesStyle) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style,
            color: None,
        }
    }

    /// Sets an explicit colour.
    pub fn color(mut self, rgb: (u8, u8, u8)) -> Self {
        self.color = Some(rgb);
        self
    }
}

/// A circle outline drawn in a panel, e.g. the stator clearance circle ρ = 1.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Circle {
    /// Centre abscissa.
    pub cx: f64,
    /// Centre ordinate.
    pub cy: f64,
    /// Radius (in data units of the x axis; use an equal-aspect panel to see a circle).
    pub r: f64,
    /// Legend text; empty keeps it out of the legend.
    pub label: String,
    /// Dashed rather than solid outline.
    pub dashed: bool,
}

impl Circle {
    /// A dashed dark-grey circle outline.
    pub fn dashed(cx: f64, cy: f64, r: f64, label: impl Into<String>) -> Self {
        Self {
            cx,
            cy,
            r,
            label: label.into(),
            dashed: true,
        }
    }

    /// A solid dark-grey circle outline.
    pub fn solid(cx: f64, cy: f64, r: f64, label: impl Into<String>) -> Self {
        Self {
            dashed: false,
            ..Self::dashed(cx, cy, r, label)
        }
    }
}

/// One set of axes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    /// Title above the axes (may be empty).
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// Data series, drawn in order.
    pub series: Vec<Series>,
    /// Use the same data-per-pixel scale on both axes (orbits); the ranges
    /// are widened as needed.
    pub equal_aspect: bool,
    /// Circle outlines (included in automatic ranges).
    pub circles: Vec<Circle>,
    /// Fixed x range; `None` fits the data with a 5 % margin.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` fits the data with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
    /// Dashed vertical lines at `x`, with legend labels (empty: no legend entry).
    pub vlines: Vec<(f64, String)>,
    /// Put the legend in a box to the right of the axes (as region maps do) rather than in
    /// the corner inside them that hides the least data: for many or long entries.
    pub legend_outside: bool,
}

impl Panel {
    /// An empty panel with a title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}

/// A figure: a title over a grid of panels.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title over all panels (may be empty).
    pub title: String,
    /// Panels, filled into the grid row by row.
    pub panels: Vec<Panel>,
    /// Grid `(rows, cols)`.  Zero entries count as one; if the grid has fewer
    /// cells than panels, rows are added.
    pub layout: (usize, usize),
    /// Image size in pixels `(width, height)`; the SVG uses the same size.
    pub size: (u32, u32),
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            panels: Vec::new(),
            layout: (1, 1),
            size: (1200, 900),
        }
    }
}

/// A map of regions over a rectangular grid of parameter values, e.g. the
/// response type over (Ω, μ₀).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionMap {
    /// Title over the map (may be empty); each line is a caption of its own, the lines
    /// after the first smaller (for the parameter values).
    pub title: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis.
    pub y_label: String,
    /// The `nx` cell centres along x, monotonic.
    pub x: Vec<f64>,
    /// The `ny` cell centres along y, monotonic.
    pub y: Vec<f64>,
    /// Region index per cell, row-major with x fastest: `cells[j * nx + i]`.
    pub cells: Vec<usize>,
    /// Region names and fill colours, indexed by the values in `cells`.
    /// Only regions that occur in `cells` appear in the legend.
    pub regions: Vec<(String, (u8, u8, u8))>,
    /// Curves drawn over the cells (e.g. a dashed lift-off boundary).
    pub curves: Vec<Series>,
    /// A hatched layer over some cells, drawn between the cells and the curves.
    pub hatch: Option<Hatch>,
    /// Cells outlined (a coloured frame around each marked cell, over the hatching); one
    /// legend entry, like [`Hatch`].
    pub outline: Option<Hatch>,
    /// A logarithmic x axis (the cell centres must then be positive; edges are the
    /// geometric midpoints).
    pub x_log: bool,
    /// Image size in pixels `(width, height)`.
    pub size: (u32, u32),
}

/// Diagonal hatching over the cells of a [`RegionMap`] where `cells` is true (same order
/// as `RegionMap::cells`), so that the region colours under it stay visible; one legend
/// entry `label` (none if empty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Hatch {
    /// Hatched or not, per cell.
    pub cells: Vec<bool>,
    /// Legend text.
    pub label: String,
    /// Line colour.
    pub color: (u8, u8, u8),
}

impl Default for RegionMap {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x: Vec::new(),
            y: Vec::new(),
            cells: Vec::new(),
            regions: Vec::new(),
            curves: Vec::new(),
            hatch: None,
            outline: None,
            x_log: false,
            size: (1000, 750),
        }
    }
}

/// Writes `fig` to `<stem>.png` and `<stem>.svg` (the suffix is appended, so
/// a stem containing dots is kept whole) and returns both paths.  The parent
/// directory is created if missing.
pub fn save_figure(fig: &Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let labels = fig.panels.iter().flat_map(|p| [&p.x_label, &p.y_label]);
    check_units(labels, stem)?;
    save_both(
        stem,
        fig.size,
        |root| draw_figure(root, fig, true),
        |root| draw_figure(root, fig, false),
    )
}

/// Writes `map` to `<stem>.png` and `<stem>.svg` and returns both paths.
///
/// Fails with [`PlotError::Invalid`] if `cells.len() != x.len() * y.len()`,
/// if a cell names a region that is not in `regions`, or if a cell centre is
/// not finite.
pub fn save_region_map(map: &RegionMap, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let png = with_suffix(stem, "png");
    check_units([&map.x_label, &map.y_label], stem)?;
    validate_region_map(map).map_err(|message| PlotError::Invalid {
        path: png.clone(),
        message,
    })?;
    save_both(
        stem,
        map.size,
        |root| draw_region_map(root, map, true),
        |root| draw_region_map(root, map, false),
    )
}

/// Whether an axis label states its unit: an empty label (no axis description) does; any
/// other must end with the unit in parentheses after a space, e.g. `τ (non-dimensional)`, `v (m/s)`,
/// `Ω (drive speed, units of ω_b)`.
pub fn axis_label_has_unit(label: &str) -> bool {
    let l = label.trim();
    if l.is_empty() {
        return true;
    }
    let Some(body) = l.strip_suffix(')') else {
        return false;
    };
    // The matching opening parenthesis of the final ')'.
    let mut depth = 0;
    for (i, c) in body.char_indices().rev() {
        match c {
            ')' => depth += 1,
            '(' if depth == 0 => {
                let before = &body[..i];
                return !body[i + 1..].trim().is_empty()
                    && before.ends_with(char::is_whitespace)
                    && !before.trim().is_empty();
            }
            '(' => depth -= 1,
            _ => {}
        }
    }
    false
}

/// Refuses a picture with an axis label that states no unit ([`axis_label_has_unit`]).
fn check_units<'l>(
    labels: impl IntoIterator<Item = &'l String>,
    stem: &Path,
) -> Result<(), PlotError> {
    match labels.into_iter().find(|l| !axis_label_has_unit(l)) {
        Some(bad) => Err(PlotError::Invalid {
            path: with_suffix(stem, "png"),
            message: format!(
                "axis label {bad:?} states no unit: end it with the unit in parentheses, \
                 e.g. \"τ (non-dimensional)\""
            ),
        }),
        None => Ok(()),
    }
}

/// Joins points `(x, y)` of a boundary found column by column (several `y` per `x`
/// possible, columns in increasing or decreasing `x`) into polylines, separated by NaN:
/// each point continues the open branch whose last point is nearest in `y` (closest pairs
/// first), if within `max_jump`; a branch that finds no point in a column ends, and a point
/// that finds no branch starts one. A column more than 1.5 smallest steps from the previous
/// ends every branch. So no segment joins points that are not neighbours on the curve.
pub fn trace_branches(pts: &[(f64, f64)], max_jump: f64) -> (Vec<f64>, Vec<f64>) {
    let mut cols: Vec<(f64, Vec<f64>)> = Vec::new();
    for &(x, y) in pts.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
        match cols.iter_mut().find(|c| c.0 == x) {
            Some(c) => c.1.push(y),
            None => cols.push((x, vec![y])),
        }
    }
    cols.sort_by(|a, b| a.0.total_cmp(&b.0));
    let step = cols
        .windows(2)
        .map(|w| w[1].0 - w[0].0)
        .fold(f64::INFINITY, f64::min);
    let mut open: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut done: Vec<Vec<(f64, f64)>> = Vec::new();
    for (i, (x, ys)) in cols.iter().enumerate() {
        if i > 0 && x - cols[i - 1].0 > 1.5 * step {
            done.append(&mut open);
        }
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (b, br) in open.iter().enumerate() {
            let last = br.last().map_or(f64::NAN, |p| p.1);
            for (k, y) in ys.iter().enumerate() {
                let d = (y - last).abs();
                if d <= max_jump {
                    pairs.push((d, b, k));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut used_b, mut used_k) = (vec![false; open.len()], vec![false; ys.len()]);
        let mut next: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut old: Vec<Option<Vec<(f64, f64)>>> = open.drain(..).map(Some).collect();
        for (_, b, k) in pairs {
            if !used_b[b] && !used_k[k] {
                used_b[b] = true;
                used_k[k] = true;
                let mut br = old[b].take().unwrap_or_default();
                br.push((*x, ys[k]));
                next.push(br);
            }
        }
        done.extend(old.into_iter().flatten());
        for (k, y) in ys.iter().enumerate() {
            if !used_k[k] {
                next.push(vec![(*x, *y)]);
            }
        }
        open = next;
    }
    done.append(&mut open);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for br in done {
        for (x, y) in br {
            xs.push(x);
            ys.push(y);
        }
        xs.push(f64::NAN);
        ys.push(f64::NAN);
    }
    (xs, ys)
}

// ---------------------------------------------------------------------------
// Output plumbing

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

fn save_both(
    stem: &Path,
    size: (u32, u32),
    draw_png: impl for<'b> FnOnce(
        &DrawingArea<BitMapBackend<'b>, Shift>,
    ) -> DrawResult<BitMapBackend<'b>>,
    draw_svg: impl for<'b> FnOnce(&DrawingArea<SVGBackend<'b>, Shift>) -> DrawResult<SVGBackend<'b>>,
) -> Result<Vec<PathBuf>, PlotError> {
    ensure_font()?;
    let png = with_suffix(stem, "png");
    let svg = with_suffix(stem, "svg");
    let (w, h) = size;
    if w == 0 || h == 0 || w > MAX_DIMENSION || h > MAX_DIMENSION {
        return Err(PlotError::Invalid {
            path: png,
            message: format!("image size {w}x{h} is outside 1..={MAX_DIMENSION} pixels"),
        });
    }
    if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: png.clone(),
            source,
        })?;
    }
    let fail = |path: &Path, e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    // Drawn into temporary files (same directory, same extension), then renamed: a reader
    // never sees half a picture.
    let (png_tmp, svg_tmp) = (tmp_path(&png), tmp_path(&svg));
    {
        let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
        draw_png(&root).map_err(|e| fail(&png, &e))?;
        root.present().map_err(|e| fail(&png, &e))?;
    }
    {
        let root = SVGBackend::new(&svg_tmp, size).into_drawing_area();
        draw_svg(&root).map_err(|e| fail(&svg, &e))?;
        root.present().map_err(|e| fail(&svg, &e))?;
    }
    for (tmp, dst) in [(&png_tmp, &png), (&svg_tmp, &svg)] {
        std::fs::rename(tmp, dst).map_err(|source| PlotError::Io {
            path: dst.clone(),
            source,
        })?;
    }
    Ok(vec![png, svg])
}

/// `dir/.stem.tmpPID.ext` next to `path`, keeping the extension (the bitmap backend picks
/// the format from it).
fn tmp_path(path: &Path) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("plot");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("");
    path.with_file_name(format!(".{stem}.tmp{}.{ext}", std::process::id()))
}

// ---------------------------------------------------------------------------
// Styling helpers

fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

fn text(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&BLACK)
}

/// Default curve colours over region maps: black first, then dark palette colours.
pub const CURVE_PALETTE: [(u8, u8, u8); 5] = [
    (0, 0, 0),
    (0, 114, 178),
    (213, 94, 0),
    (204, 121, 167),
    (0, 158, 115),
];
const CIRCLE_COLOR: RGBColor = RGBColor(60, 60, 60);
const GRID_COLOR: RGBColor = RGBColor(225, 225, 225);

/// Font and line sizes, scaled with the size of one panel, and whether the
/// target is a raster image.
#[derive(Clone, Copy)]
struct Metrics {
    s: f64,
    /// plotters fills wide raster polylines as one polygon, which leaves
    /// holes where a line crosses itself and spikes at acute corners; on
    /// raster backends solid lines are therefore drawn segment by segment.
    raster: bool,
}

impl Metrics {
    fn for_cell(w: u32, h: u32, raster: bool) -> Self {
        let short = f64::from(w).min(f64::from(h) * 4.0 / 3.0);
        Self {
            s: (short / 620.0).clamp(0.6, 3.0),
            raster,
        }
    }
    fn px(self, v: f64) -> f64 {
        (v * self.s).round().max(1.0)
    }
    fn tick(self) -> f64 {
        self.px(15.0)
    }
    fn axis(self) -> f64 {
        self.px(17.0)
    }
    fn title(self) -> f64 {
        self.px(19.0)
    }
    fn legend(self) -> f64 {
        self.px(14.0)
    }
    fn line_width(self) -> u32 {
        2
    }
    fn dash(self) -> (i32, i32) {
        (self.px(8.0) as i32, self.px(5.0) as i32)
    }
}

// ---------------------------------------------------------------------------
// Ranges and geometry

fn finite_pairs<'a>(x: &'a [f64], y: &'a [f64]) -> impl Iterator<Item = (f64, f64)> + 'a {
    x.iter()
        .zip(y)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
}

#[derive(Clone, Copy)]
struct Extent {
    lo: f64,
    hi: f64,
}

impl Extent {
    fn empty() -> Self {
        Self {
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
        }
    }
    fn add(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = self.lo.min(v);
            self.hi = self.hi.max(v);
        }
    }
    /// A usable, non-degenerate range: the data range plus `margin` of its
    /// span on each side; `(0, 1)` if there was no data.
    fn to_range(self, margin: f64) -> (f64, f64) {
        if self.lo > self.hi {
            return (0.0, 1.0);
        }
        let span = self.hi - self.lo;
        let r = if span > 0.0 && span.is_finite() {
            (self.lo - margin * span, self.hi + margin * span)
        } else {
            pad(self.lo)
        };
        sanitize(r)
    }
}

/// A range around a single value.
fn pad(v: f64) -> (f64, f64) {
    let d = if v == 0.0 { 1.0 } else { 0.1 * v.abs() };
    (v - d, v + d)
}

/// Orders a range, pads it if degenerate, and falls back to `(0, 1)` if it
/// is not finite.
fn sanitize((a, b): (f64, f64)) -> (f64, f64) {
    if !(a.is_finite() && b.is_finite()) {
        return (0.0, 1.0);
    }
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    let (lo, hi) = if hi > lo { (lo, hi) } else { pad(lo) };
    if lo.is_finite() && hi.is_finite() && hi - lo > 0.0 && (hi - lo).is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

fn explicit(r: Option<(f64, f64)>) -> Option<(f64, f64)> {
    r.filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(sanitize)
}

/// Widens one of the ranges so that one data unit spans the same number of
/// pixels on both axes.
fn equalize(xr: (f64, f64), yr: (f64, f64), pw: u32, ph: u32) -> ((f64, f64), (f64, f64)) {
    let (pw, ph) = (f64::from(pw.max(1)), f64::from(ph.max(1)));
    let upp = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
    let widen = |r: (f64, f64), px: f64| {
        let c = 0.5 * (r.0 + r.1);
        let half = 0.5 * upp * px;
        sanitize((c - half, c + half))
    };
    (widen(xr, pw), widen(yr, ph))
}

/// Maps data to plotting-area pixels (for thinning and legend placement).
#[derive(Clone, Copy)]
struct View {
    x: (f64, f64),
    y: (f64, f64),
    w: f64,
    h: f64,
    /// A logarithmic x axis (`x.0 > 0`).
    xlog: bool,
}

impl View {
    fn xaxis(self) -> Axis {
        Axis::new(self.x, self.xlog)
    }
    fn pixel(self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            self.xaxis().frac(x) * self.w,
            (self.y.1 - y) / (self.y.1 - self.y.0) * self.h,
        )
    }
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x.0 && x <= self.x.1 && y >= self.y.0 && y <= self.y.1
    }

    /// Liang–Barsky clipping of the segment `a`–`b` to the view, in the coordinates the
    /// pixels are linear in (so a clipped end lies on the straight line drawn).
    fn clip(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let ax = self.xaxis();
        if ax.log && !(a.0 > 0.0 && b.0 > 0.0) {
            return None;
        }
        let (a0, b0) = (a, b);
        let (a, b) = ((ax.t(a.0), a.1), (ax.t(b.0), b.1));
        let (x0, x1) = (ax.t(self.x.0), ax.t(self.x.1));
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let mut t0: f64 = 0.0;
        let mut t1: f64 = 1.0;
        for (p, q) in [
            (-dx, a.0 - x0),
            (dx, x1 - a.0),
            (-dy, a.1 - self.y.0),
            (dy, self.y.1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    t0 = t0.max(t);
                } else {
                    t1 = t1.min(t);
                }
            }
        }
        if t0 > t1 {
            return None;
        }
        let at = |t: f64| (ax.inv(a.0 + t * dx), a.1 + t * dy);
        Some((
            if t0 > 0.0 { at(t0) } else { a0 },
            if t1 < 1.0 { at(t1) } else { b0 },
        ))
    }

    /// Splits a series into drawable polylines: broken at non-finite values,
    /// clipped to the view, and thinned so that consecutive kept points fall
    /// on different output pixels (`px` is the backend's own data-to-pixel
    /// map, so nothing visible is lost).  The last point of a run replaces
    /// the last kept point if both fall on the same pixel.
    fn polylines(
        &self,
        x: &[f64],
        y: &[f64],
        px: &dyn Fn((f64, f64)) -> (i32, i32),
    ) -> Vec<Vec<(f64, f64)>> {
        let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut cur: Vec<(f64, f64)> = Vec::new();
        let mut last_px = (0, 0);
        let mut pending: Option<(f64, f64)> = None; // skipped point on the last kept pixel
        let mut prev: Option<(f64, f64)> = None;
        let mut flush = |cur: &mut Vec<(f64, f64)>, pending: &mut Option<(f64, f64)>| {
            if let (Some(p), Some(last)) = (pending.take(), cur.last_mut()) {
                *last = p;
            }
            if cur.len() >= 2 {
                out.push(std::mem::take(cur));
            } else {
                cur.clear();
            }
        };
        for (&a, &b) in x.iter().zip(y) {
            let p = (a, b);
            if !(a.is_finite() && b.is_finite()) {
                flush(&mut cur, &mut pending);
                prev = None;
                continue;
            }
            let Some(q) = prev.replace(p) else {
                continue;
            };
            let Some((c0, c1)) = self.clip(q, p) else {
                flush(&mut cur, &mut pending);
                continue;
            };
            if cur.is_empty() || c0 != q {
                // A new run starts here (first segment, or re-entering the view).
                flush(&mut cur, &mut pending);
                cur.push(c0);
                last_px = px(c0);
            }
            let p1 = px(c1);
            if p1 != last_px {
                pending = None;
                cur.push(c1);
                last_px = p1;
            } else if cur.len() >= 2 {
                pending = Some(c1);
            }
            if c1 != p {
                // Leaving the view.
                flush(&mut cur, &mut pending);
            }
        }
        flush(&mut cur, &mut pending);
        out
    }

    /// Finite points inside the view, at most one per output pixel.
    fn points(
        &self,
        x: &[f64],
        y: &[f64],
        px: &dyn Fn((f64, f64)) -> (i32, i32),
    ) -> Vec<(f64, f64)> {
        let mut seen = HashSet::new();
        finite_pairs(x, y)
            .filter(|&p| self.contains(p) && seen.insert(px(p)))
            .collect()
    }
}

fn circle_points(c: &Circle) -> (Vec<f64>, Vec<f64>) {
    if !(c.cx.is_finite() && c.cy.is_finite() && c.r.is_finite() && c.r > 0.0) {
        return (Vec::new(), Vec::new());
    }
    let n = 360;
    (0..=n)
        .map(|k| {
            let t = std::f64::consts::TAU * f64::from(k) / f64::from(n);
            (c.cx + c.r * t.cos(), c.cy + c.r * t.sin())
        })
        .unzip()
}

/// Coarse occupancy grid of the plotting area, used to put the legend in the
/// corner that hides the least data.
struct Occupancy {
    cell: f64,
    nx: usize,
    ny: usize,
    hit: Vec<bool>,
}

impl Occupancy {
    fn new(w: u32, h: u32) -> Self {
        let cell = 8.0;
        let nx = (f64::from(w) / cell).ceil() as usize + 1;
        let ny = (f64::from(h) / cell).ceil() as usize + 1;
        Self {
            cell,
            nx,
            ny,
            hit: vec![false; nx * ny],
        }
    }
    fn mark(&mut self, (u, v): (f64, f64)) {
        if u.is_finite() && v.is_finite() && u >= 0.0 && v >= 0.0 {
            let (i, j) = ((u / self.cell) as usize, (v / self.cell) as usize);
            if i < self.nx && j < self.ny {
                self.hit[j * self.nx + i] = true;
            }
        }
    }
    fn mark_polyline(&mut self, view: &View, pts: &[(f64, f64)]) {
        for w in pts.windows(2) {
            let (a, b) = (view.pixel(w[0]), view.pixel(w[1]));
            let steps = ((b.0 - a.0).hypot(b.1 - a.1) / (self.cell * 0.5))
                .ceil()
                .max(1.0);
            for k in 0..=(steps as usize) {
                let t = k as f64 / steps;
                self.mark((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
            }
        }
    }
    fn count(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> usize {
        let c = |v: f64, n: usize| ((v / self.cell).max(0.0) as usize).min(n - 1);
        let mut n = 0;
        for j in c(y0, self.ny)..=c(y1, self.ny) {
            for i in c(x0, self.nx)..=c(x1, self.nx) {
                n += usize::from(self.hit[j * self.nx + i]);
            }
        }
        n
    }
}

// ---------------------------------------------------------------------------
// Figures

fn grid(layout: (usize, usize), n: usize) -> (usize, usize) {
    let cols = layout.1.max(1);
    let mut rows = layout.0.max(1);
    if rows * cols < n {
        rows = n.div_ceil(cols);
    }
    (rows, cols)
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
    raster: bool,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let (rows, cols) = grid(fig.layout, fig.panels.len());
    let m = Metrics::for_cell(w / cols as u32, h / rows as u32, raster);
    let body = if fig.title.trim().is_empty() {
        root.clone()
    } else {
        let t = root.margin(m.px(6.0) as i32, 0, 0, 0);
        draw_titles(&t, &fig.title, (m.px(22.0), m.px(22.0)), m)?
    };
    for (panel, area) in fig.panels.iter().zip(body.split_evenly((rows, cols))) {
        draw_panel(&area, panel, m)?;
    }
    Ok(())
}

/// Width in pixels of `s` set in the embedded font at `px` pixels (as the figures measure it).
pub fn text_width(s: &str, px: f64) -> u32 {
    let fallback = (s.chars().count() as f64 * px * 0.6) as u32;
    if ensure_font().is_err() {
        return fallback;
    }
    text(px).font.box_size(s).map_or(fallback, |b| b.0)
}

/// How a title is set in `max_w` pixels: each of its lines (`\n`) at `sizes.0` pixels for
/// the first and `sizes.1` for the others, broken where it is too wide (after ", ", ": ",
/// "; ", else between words) and, for a single word that is still too wide, at a smaller
/// size. Returns the lines with their sizes; every line is at most `max_w` wide.
pub fn title_layout(title: &str, sizes: (f64, f64), max_w: u32) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (i, line) in title.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let px = if i == 0 { sizes.0 } else { sizes.1 };
        for l in wrap(line.trim(), px, max_w) {
            let mut size = px;
            while text_width(&l, size) > max_w && size > 1.0 {
                size = (size * 0.92).floor().max(1.0);
            }
            out.push((l, size));
        }
    }
    out
}

/// Greedy line breaking of `line` at `px` into lines of at most `max_w` pixels where it can
/// (a single word wider than `max_w` stays on its own line).
fn wrap(line: &str, px: f64, max_w: u32) -> Vec<String> {
    let fits = |s: &str| text_width(s, px) <= max_w;
    if fits(line) {
        return vec![line.to_string()];
    }
    // Chunks ending at a separator, each then split into words if still too wide.
    let mut chunks: Vec<String> = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        cur.push(c);
        if matches!(c, ',' | ':' | ';') && chars.peek() == Some(&' ') {
            chunks.push(std::mem::take(&mut cur));
        }
    }
    chunks.push(cur);
    let pieces: Vec<String> = chunks
        .into_iter()
        .flat_map(|c| {
            if fits(c.trim()) {
                vec![c]
            } else {
                c.split_inclusive(' ').map(str::to_string).collect()
            }
        })
        .collect();
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for p in pieces {
        let joined = format!("{cur}{p}");
        if cur.trim().is_empty() || fits(joined.trim()) {
            cur = joined;
        } else {
            lines.push(cur.trim().to_string());
            cur = p;
        }
    }
    if !cur.trim().is_empty() {
        lines.push(cur.trim().to_string());
    }
    lines
}

/// Draws `title` centred at the top of `area` as [`title_layout`] sets it (within the
/// area's width less a margin each side) and returns the area below it.
fn draw_titles<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    sizes: (f64, f64),
    m: Metrics,
) -> Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, _) = area.dim_in_pixel();
    let max_w = w.saturating_sub(2 * m.px(8.0) as u32).max(1);
    let mut body = area.clone();
    for (line, size) in title_layout(title, sizes, max_w) {
        body = body.titled(&line, text(size))?;
    }
    Ok(body)
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

/// One axis: the range `lo..hi` in data units, linear or logarithmic (base 10; then
/// `0 < lo < hi`). Data are mapped to pixels linearly in `t(v)` (`v` or `log10 v`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Axis {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Axis {
    fn linear(r: (f64, f64)) -> Self {
        Self {
            lo: r.0,
            hi: r.1,
            log: false,
        }
    }
    /// A logarithmic axis if asked for and the range is positive, else linear.
    fn new(r: (f64, f64), log: bool) -> Self {
        Self {
            log: log && r.0 > 0.0 && r.1 > r.0,
            ..Self::linear(r)
        }
    }
    /// The coordinate the pixels are linear in.
    fn t(self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }
    /// Inverse of [`Axis::t`].
    fn inv(self, u: f64) -> f64 {
        if self.log {
            10f64.powf(u)
        } else {
            u
        }
    }
    /// Where `v` lies along the axis: 0 at `lo`, 1 at `hi` (in `t`).
    fn frac(self, v: f64) -> f64 {
        let (a, b) = (self.t(self.lo), self.t(self.hi));
        (self.t(v) - a) / (b - a)
    }
}

impl Ranged for Axis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        // Far outside (or a non-positive value on a log axis): clamped well off the area.
        let f = self.frac(*v);
        let f = if f.is_nan() {
            -10.0
        } else {
            f.clamp(-10.0, 10.0)
        };
        (f64::from(limit.0) + f * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        let n = hint.max_num_points();
        if self.log {
            // Log-axis labels are short (0.2, 5): half as many again as a linear axis.
            if let Some(t) = log_ticks(self.lo, self.hi, n + n / 2) {
                return t;
            }
        }
        RangedCoordf64::from(self.lo..self.hi).key_points(n)
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Ticks of a log axis over `lo..hi`: the values `m 10^k` inside the range for the richest
/// of the mantissa sets {1}, {1, 2, 5}, {1, 2, 3, 5} that gives three to `n` ticks; else the
/// decades if there are two; `None` if not (a short range: linear ticks serve better).
fn log_ticks(lo: f64, hi: f64, n: usize) -> Option<Vec<f64>> {
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    if k1 - k0 > 300 {
        return None;
    }
    let within = |v: f64| v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12);
    let set = |ms: &[u32]| -> Vec<f64> {
        (k0..=k1)
            .flat_map(|k| {
                ms.iter()
                    .map(move |m| format!("{m}e{k}").parse::<f64>().unwrap_or(0.0))
            })
            .filter(|&v| within(v))
            .collect()
    };
    let mut best = None;
    for ms in [&[1u32][..], &[1, 2, 5], &[1, 2, 3, 5]] {
        let t = set(ms);
        if t.len() <= n.max(3) && t.len() >= 3 {
            best = Some(t);
        }
    }
    // Too narrow for three of any set: the decades if the range holds two of them (a
    // narrow panel over a decade and a bit, as Fig. 9's quick composite), else none.
    best.or_else(|| Some(set(&[1])).filter(|t| t.len() >= 2))
}

/// How many tick labels to ask plotters for on a plotting area of `w` x `h` pixels.
fn tick_counts(w: u32, h: u32, m: Metrics) -> (usize, usize) {
    (
        (f64::from(w) / (m.s * 80.0)).clamp(2.0, 10.0) as usize,
        (f64::from(h) / (m.s * 50.0)).clamp(2.0, 10.0) as usize,
    )
}

/// How tick values are printed: fixed or scientific, with a number of decimals.
#[derive(Clone, Copy, Debug, PartialEq)]
enum TickFormat {
    Fixed(usize),
    Sci(usize),
    /// Shortest round-trip decimal of each value (log-axis ticks `m 10^k`).
    Shortest,
}

/// Prints a tick value, with a true minus sign and without "-0".
fn format_tick(v: f64, f: TickFormat) -> String {
    let s = match f {
        TickFormat::Fixed(d) => format!("{v:.d$}"),
        TickFormat::Sci(d) => format!("{v:.d$e}"),
        TickFormat::Shortest => format!("{v}"),
    };
    let s = match s.strip_prefix('-') {
        Some(rest) if rest.parse::<f64>() == Ok(0.0) => rest.to_string(),
        _ => s,
    };
    s.replace('-', "\u{2212}")
}

/// The tick values plotters draws for axis `a` when asked for `n` labels.
fn tick_values(a: Axis, n: usize) -> Vec<f64> {
    a.key_points(n)
}

/// The shortest format that prints every tick value of `a` accurately;
/// scientific for magnitudes of 10⁵ and above or below 10⁻³.  Ticks of a log axis are
/// printed each with its own shortest decimals (0.1, 0.2, 0.5, 1, 2).
fn tick_format(a: Axis, n: usize) -> TickFormat {
    if a.log && log_ticks(a.lo, a.hi, n + n / 2).is_some() {
        return TickFormat::Shortest;
    }
    let r = (a.lo, a.hi);
    let ticks = tick_values(a, n);
    let max = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let sci = max >= 1e5 || (max > 0.0 && max < 1e-3);
    let tol = 1e-6 * (r.1 - r.0).abs() / n.max(1) as f64;
    let make = |d| {
        if sci {
            TickFormat::Sci(d)
        } else {
            TickFormat::Fixed(d)
        }
    };
    (0..=10)
        .map(make)
        .find(|&f| {
            ticks.iter().all(|&v| {
                format_tick(v, f)
                    .replace('\u{2212}', "-")
                    .parse::<f64>()
                    .is_ok_and(|p| (p - v).abs() <= tol)
            })
        })
        .unwrap_or(make(10))
}

/// Width in pixels of the widest tick label drawn for `r`.
fn tick_label_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    a: Axis,
    n: usize,
    m: Metrics,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text(m.tick());
    let f = tick_format(a, n);
    let mut w = 0;
    for v in tick_values(a, n) {
        w = w.max(area.estimate_text_size(&format_tick(v, f), &style)?.0);
    }
    Ok(w)
}

/// Builds the axes on `area`, with label areas sized to the tick labels and
/// axis descriptions actually drawn.
fn build_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    xa: Axis,
    yr: (f64, f64),
    m: Metrics,
    (x_label, y_label): (&str, &str),
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    // plotters puts tick labels 15 px (tick + gap) from the axis and the
    // axis description flush with the outer edge of the label area.
    let desc = |l: &str| {
        if l.is_empty() {
            0.0
        } else {
            m.axis() + m.px(6.0)
        }
    };
    let x_area = m.tick() + 16.0 + desc(x_label);
    let (aw, ah) = area.dim_in_pixel();
    let (_, ny) = tick_counts(aw, ah.saturating_sub(x_area as u32), m);
    let tick_w = tick_label_width(area, Axis::linear(yr), ny, m)?;
    let y_area = f64::from(tick_w) + 18.0 + desc(y_label);
    ChartBuilder::on(area)
        .margin_top(m.px(8.0) as i32)
        .margin_right(m.px(18.0) as i32)
        .margin_left(m.px(4.0) as i32)
        .margin_bottom(m.px(4.0) as i32)
        .x_label_area_size(x_area as i32)
        .y_label_area_size(y_area as i32)
        .build_cartesian_2d(xa, Axis::linear(yr))
}

fn configure_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x_label: &str,
    y_label: &str,
    m: Metrics,
    grid: bool,
) -> DrawResult<DB> {
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let (nx, ny) = tick_counts(pw, ph, m);
    let (xa, ya) = {
        let c = chart.as_coord_spec();
        (*c.x_spec(), *c.y_spec())
    };
    let fx = tick_format(xa, nx);
    let fy = tick_format(ya, ny);
    let x_fmt = move |v: &f64| format_tick(*v, fx);
    let y_fmt = move |v: &f64| format_tick(*v, fy);
    let grid_style = if grid {
        ShapeStyle::from(&GRID_COLOR).stroke_width(1)
    } else {
        ShapeStyle::from(&TRANSPARENT)
    };
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(text(m.tick()))
        .axis_desc_style(text(m.axis()))
        .axis_style(BLACK.stroke_width(1))
        .bold_line_style(grid_style)
        .light_line_style(TRANSPARENT)
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .draw()
}

/// Draws a frame around the plotting area (the mesh only draws two axes).
fn draw_frame<DB: DrawingBackend>(chart: &Chart<'_, DB>) -> DrawResult<DB> {
    let area = chart.plotting_area();
    let (xr, yr) = (area.get_x_range(), area.get_y_range());
    area.draw(&Rectangle::new(
        [(xr.start, yr.start), (xr.end, yr.end)],
        BLACK.stroke_width(1),
    ))
}

/// What a legend entry looks like.
#[derive(Clone, Copy)]
enum Mark {
    Line,
    Dashed,
    Dot,
    Ring,
}

impl From<SeriesStyle> for Mark {
    fn from(style: SeriesStyle) -> Self {
        match style {
            SeriesStyle::Line => Mark::Line,
            SeriesStyle::Dashed => Mark::Dashed,
            SeriesStyle::Points => Mark::Dot,
            SeriesStyle::Rings => Mark::Ring,
        }
    }
}

/// Draws one line, dashed line or point series and returns the data points
/// that were drawn (for legend placement).
#[allow(clippy::too_many_arguments)]
fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    view: &View,
    occ: &mut Occupancy,
    x: &[f64],
    y: &[f64],
    mark: Mark,
    color: RGBColor,
    label: &str,
    m: Metrics,
) -> DrawResult<DB> {
    let style = color.stroke_width(m.line_width());
    let (dash, gap) = m.dash();
    let sample = (m.px(26.0) as i32).max(12);
    let px = |p: (f64, f64)| chart.backend_coord(&p);
    mark_occupancy(occ, view, x, y, mark, &px);
    let anno = match mark {
        Mark::Line | Mark::Dashed => {
            let runs = view.polylines(x, y, &px);
            if matches!(mark, Mark::Line) && m.raster {
                let segments = runs.iter().flat_map(|r| r.windows(2));
                chart.draw_series(segments.map(|w| PathElement::new(w.to_vec(), style)))?
            } else if matches!(mark, Mark::Line) {
                chart.draw_series(runs.into_iter().map(|r| PathElement::new(r, style)))?
            } else {
                chart.draw_series(
                    runs.into_iter()
                        .map(|r| DashedPathElement::new(r, dash, gap, style)),
                )?
            }
        }
        Mark::Dot => {
            let pts = view.points(x, y, &px);
            let r = m.px(2.5) as i32;
            chart.draw_series(
                pts.into_iter()
                    .map(|p| plotters::element::Circle::new(p, r, color.filled())),
            )?
        }
        Mark::Ring => {
            let pts = view.points(x, y, &px);
            let r = m.px(3.0) as i32;
            chart.draw_series(
                pts.into_iter()
                    .map(|p| plotters::element::Circle::new(p, r, color.stroke_width(1))),
            )?
        }
    };
    if !label.is_empty() {
        anno.label(label);
        match mark {
            Mark::Line => {
                anno.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + sample, y)], style));
            }
            Mark::Dashed => {
                anno.legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + sample, y)], dash, gap, style)
                });
            }
            Mark::Dot => {
                let r = m.px(3.5) as i32;
                anno.legend(move |(x, y)| {
                    plotters::element::Circle::new((x + sample / 2, y), r, color.filled())
                });
            }
            Mark::Ring => {
                let r = m.px(3.5) as i32;
                anno.legend(move |(x, y)| {
                    plotters::element::Circle::new((x + sample / 2, y), r, color.stroke_width(1))
                });
            }
        }
    }
    Ok(())
}

/// One thing drawn in a panel: a series, a vertical line or a circle, in drawing order.
struct Item<'p> {
    x: Vec<f64>,
    y: Vec<f64>,
    mark: Mark,
    color: RGBColor,
    label: &'p str,
    /// Drawn over a wide white line first, so it stays visible on top of dense data.
    halo: bool,
}

/// What `panel` draws over the ranges `xr`, `yr`, in drawing order: the series, then the
/// vertical lines, then the circles (on top: the clearance circle stays visible under a
/// thick orbit).
fn panel_items(panel: &Panel, xr: (f64, f64), yr: (f64, f64)) -> Vec<Item<'_>> {
    let mut items = Vec::new();
    let mut next_color = 0;
    for s in &panel.series {
        let color = s.color.map(rgb).unwrap_or_else(|| {
            next_color += 1;
            rgb(PALETTE[(next_color - 1) % PALETTE.len()])
        });
        items.push(Item {
            x: s.x.clone(),
            y: s.y.clone(),
            mark: Mark::from(s.style),
            color,
            label: &s.label,
            halo: false,
        });
    }
    for (x, label) in &panel.vlines {
        if !(x.is_finite() && *x >= xr.0 && *x <= xr.1) {
            continue;
        }
        let color = if panel.vlines.len() == 1 {
            CIRCLE_COLOR
        } else {
            next_color += 1;
            rgb(PALETTE[(next_color - 1) % PALETTE.len()])
        };
        items.push(Item {
            x: vec![*x, *x],
            y: vec![yr.0, yr.1],
            mark: Mark::Dashed,
            color,
            label,
            halo: false,
        });
    }
    for c in &panel.circles {
        let (cx, cy) = circle_points(c);
        if cx.is_empty() {
            continue;
        }
        items.push(Item {
            x: cx,
            y: cy,
            mark: if c.dashed { Mark::Dashed } else { Mark::Line },
            color: CIRCLE_COLOR,
            label: &c.label,
            halo: true,
        });
    }
    items
}

/// The chart of a panel on `area` and the ranges it shows (widened for equal aspect).
#[allow(clippy::type_complexity)]
fn panel_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    panel: &Panel,
    (xr, yr): ((f64, f64), (f64, f64)),
    m: Metrics,
) -> Result<(Chart<'a, DB>, View), DrawingAreaErrorKind<DB::ErrorType>> {
    let labels = (panel.x_label.as_str(), panel.y_label.as_str());
    let (mut xr, mut yr) = (xr, yr);
    let mut chart = build_chart(area, Axis::linear(xr), yr, m, labels)?;
    if panel.equal_aspect {
        // The new ranges may change the tick label width and so the plotting
        // area: iterate once more on the area actually obtained.
        let (xr0, yr0) = (xr, yr);
        for _ in 0..2 {
            let (pw, ph) = chart.plotting_area().dim_in_pixel();
            (xr, yr) = equalize(xr0, yr0, pw, ph);
            chart = build_chart(area, Axis::linear(xr), yr, m, labels)?;
        }
    }
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let view = View {
        x: xr,
        y: yr,
        w: f64::from(pw),
        h: f64::from(ph),
        xlog: false,
    };
    Ok((chart, view))
}

/// The plotting-area cells `items` would cover on `chart` (nothing is drawn).
fn occupancy<DB: DrawingBackend>(chart: &Chart<'_, DB>, view: &View, items: &[Item]) -> Occupancy {
    let mut occ = Occupancy::new(view.w as u32, view.h as u32);
    let px = |p: (f64, f64)| chart.backend_coord(&p);
    for it in items {
        mark_occupancy(&mut occ, view, &it.x, &it.y, it.mark, &px);
    }
    occ
}

/// Marks the cells a series covers, as [`draw_series`] draws it.
fn mark_occupancy(
    occ: &mut Occupancy,
    view: &View,
    x: &[f64],
    y: &[f64],
    mark: Mark,
    px: &dyn Fn((f64, f64)) -> (i32, i32),
) {
    match mark {
        Mark::Line | Mark::Dashed => {
            for r in view.polylines(x, y, px) {
                occ.mark_polyline(view, &r);
            }
        }
        Mark::Dot | Mark::Ring => {
            for p in view.points(x, y, px) {
                occ.mark(view.pixel(p));
            }
        }
    }
}

/// Whether the legend of `panel`, inside the axes it would have on all of `area`, covers
/// data in the best corner (nothing is drawn).
fn legend_would_cover_data<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    ranges: ((f64, f64), (f64, f64)),
    m: Metrics,
) -> Result<bool, DrawingAreaErrorKind<DB::ErrorType>> {
    let (chart, view) = panel_chart(area, panel, ranges, m)?;
    let items = panel_items(panel, view.x, view.y);
    let occ = occupancy(&chart, &view, &items);
    let labels: Vec<&str> = items
        .iter()
        .map(|i| i.label)
        .filter(|l| !l.is_empty())
        .collect();
    let (_, covered) = legend_position(area, &labels, &occ, view.w as u32, view.h as u32, m)?;
    Ok(covered > 0)
}

/// The ranges of a panel: the fixed ones, else everything that is drawn with a margin.
fn panel_ranges(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let mut ex = Extent::empty();
    let mut ey = Extent::empty();
    for s in &panel.series {
        for (a, b) in finite_pairs(&s.x, &s.y) {
            ex.add(a);
            ey.add(b);
        }
    }
    for c in &panel.circles {
        let (cx, cy) = circle_points(c);
        cx.into_iter().for_each(|v| ex.add(v));
        cy.into_iter().for_each(|v| ey.add(v));
    }
    for (x, _) in &panel.vlines {
        ex.add(*x);
    }
    (
        explicit(panel.x_range).unwrap_or_else(|| ex.to_range(0.04)),
        explicit(panel.y_range).unwrap_or_else(|| ey.to_range(0.06)),
    )
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    m: Metrics,
) -> DrawResult<DB> {
    let area = area.margin(
        m.px(6.0) as i32,
        m.px(6.0) as i32,
        m.px(6.0) as i32,
        m.px(6.0) as i32,
    );
    let area = if panel.title.trim().is_empty() {
        area
    } else {
        draw_titles(&area, &panel.title, (m.title(), m.title()), m)?
    };

    let (xr, yr) = panel_ranges(panel);

    let entry_labels = panel
        .circles
        .iter()
        .map(|c| c.label.as_str())
        .chain(panel.series.iter().map(|s| s.label.as_str()))
        .chain(panel.vlines.iter().map(|v| v.1.as_str()))
        .filter(|l| !l.is_empty());
    let has_legend = entry_labels.clone().next().is_some();
    // The legend goes beside the axes if asked, or if in every corner inside the axes it
    // would cover data (laid out on the axes the panel would have without it).
    let outside =
        has_legend && (panel.legend_outside || legend_would_cover_data(&area, panel, (xr, yr), m)?);
    // A legend outside the axes takes its width off the right of the panel.
    let (area, legend_area, legend_w) = if outside {
        let w = side_legend_width(&area, entry_labels, m)?;
        let (aw, _) = area.dim_in_pixel();
        let (a, l) = area.split_horizontally(aw.saturating_sub(w));
        (a, Some(l), w)
    } else {
        (area, None, 0)
    };

    let (mut chart, view) = panel_chart(&area, panel, (xr, yr), m)?;
    configure_mesh(&mut chart, &panel.x_label, &panel.y_label, m, true)?;
    let (pw, ph) = (view.w as u32, view.h as u32);
    let items = panel_items(panel, view.x, view.y);
    let mut occ = Occupancy::new(pw, ph);
    // Labels for plotters' own legend (none when the legend is outside).
    let inside = |l: &str| !outside && !l.is_empty();
    for it in &items {
        if it.halo {
            let px = |p: (f64, f64)| chart.backend_coord(&p);
            let runs = view.polylines(&it.x, &it.y, &px);
            let halo = WHITE.stroke_width(m.line_width() + 4);
            let segments = runs.iter().flat_map(|r| r.windows(2));
            chart.draw_series(segments.map(|w| PathElement::new(w.to_vec(), halo)))?;
        }
        let label = if inside(it.label) { it.label } else { "" };
        draw_series(
            &mut chart, &view, &mut occ, &it.x, &it.y, it.mark, it.color, label, m,
        )?;
    }
    draw_frame(&chart)?;

    let legend: Vec<(&str, Mark, RGBColor)> = items
        .iter()
        .filter(|i| !i.label.is_empty())
        .map(|i| (i.label, i.mark, i.color))
        .collect();
    if let Some(legend_area) = legend_area.filter(|_| !legend.is_empty()) {
        // Aligned with the top of the plotting area.
        let top = chart.plotting_area().get_base_pixel().1 - legend_area.get_base_pixel().1;
        let entries: Vec<(&str, LegendKey)> = legend
            .iter()
            .map(|&(l, mark, color)| (l, LegendKey::Mark(mark, color)))
            .collect();
        draw_side_legend(&legend_area, top, legend_w, &entries, m)?;
    } else if !legend.is_empty() {
        let labels: Vec<&str> = legend.iter().map(|l| l.0).collect();
        let (pos, _) = legend_position(&area, &labels, &occ, pw, ph, m)?;
        chart
            .configure_series_labels()
            .position(pos)
            .margin(m.px(8.0) as u32)
            .legend_area_size(m.px(34.0) as u32)
            .label_font(text(m.legend()))
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(150, 150, 150))
            .draw()?;
    }
    Ok(())
}

/// Picks the corner of the plotting area where the legend box covers the
/// fewest drawn data cells (ties: upper right, upper left, lower right, lower left);
/// returns it with the number of covered cells.
fn legend_position<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: &[&str],
    occ: &Occupancy,
    pw: u32,
    ph: u32,
    m: Metrics,
) -> Result<(SeriesLabelPosition, usize), DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text(m.legend());
    let mut tw = 0u32;
    for l in labels {
        tw = tw.max(area.estimate_text_size(l, &style)?.0);
    }
    let bw = f64::from(tw) + m.px(34.0) + 2.0 * m.px(8.0);
    let bh = labels.len() as f64 * m.legend() * 1.25 + 2.0 * m.px(8.0);
    let (w, h) = (f64::from(pw), f64::from(ph));
    let candidates = [
        (SeriesLabelPosition::UpperRight, w - bw - 5.0, 5.0),
        (SeriesLabelPosition::UpperLeft, 5.0, 5.0),
        (SeriesLabelPosition::LowerRight, w - bw - 5.0, h - bh - 5.0),
        (SeriesLabelPosition::LowerLeft, 5.0, h - bh - 5.0),
    ];
    let best = candidates
        .into_iter()
        .map(|(pos, x0, y0)| (occ.count(x0, y0, x0 + bw, y0 + bh), pos))
        .min_by_key(|(n, _)| *n)
        .map(|(n, pos)| (pos, n))
        .unwrap_or((SeriesLabelPosition::UpperRight, 0));
    Ok(best)
}

// ---------------------------------------------------------------------------
// Region maps

fn validate_region_map(map: &RegionMap) -> Result<(), String> {
    let (nx, ny) = (map.x.len(), map.y.len());
    if map.cells.len() != nx * ny {
        return Err(format!(
            "{} cells given for a {nx} x {ny} grid",
            map.cells.len()
        ));
    }
    if map.x.iter().chain(&map.y).any(|v| !v.is_finite()) {
        return Err("cell centres must be finite".into());
    }
    for h in map.hatch.iter().chain(&map.outline) {
        if h.cells.len() != map.cells.len() {
            return Err(format!(
                "{} hatch cells given for {} cells",
                h.cells.len(),
                map.cells.len()
            ));
        }
    }
    if map.x_log && map.x.iter().any(|&v| v <= 0.0) {
        return Err("a logarithmic x axis needs positive cell centres".into());
    }
    if let Some(bad) = map.cells.iter().find(|&&c| c >= map.regions.len()) {
        return Err(format!(
            "cell region {bad} but only {} regions are named",
            map.regions.len()
        ));
    }
    Ok(())
}

/// Cell edges from cell centres: midpoints inside, half a cell beyond the
/// first and last centre.
fn edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => vec![0.0, 1.0],
        1 => {
            let (a, b) = pad(c[0]);
            let h = 0.5 * (b - a);
            vec![c[0] - 0.5 * h, c[0] + 0.5 * h]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

fn range_of(e: &[f64]) -> (f64, f64) {
    let (a, b) = (e[0], e[e.len() - 1]);
    sanitize((a.min(b), a.max(b)))
}

/// Cell edges of a log axis: [`edges`] of the centres' logarithms.
fn edges_log(c: &[f64]) -> Vec<f64> {
    let l: Vec<f64> = c.iter().map(|v| v.log10()).collect();
    edges(&l).into_iter().map(|u| 10f64.powf(u)).collect()
}

/// Segments of the hatch lines `u + v = k spacing` (pixels, `v` downwards: lines rising to
/// the right) inside the rectangle `[u0, u1] x [v0, v1]`. The lines are one lattice for the
/// whole picture, so the hatching of neighbouring cells joins up.
fn hatch_segments((u0, v0, u1, v1): (i32, i32, i32, i32), spacing: i32) -> Vec<[(i32, i32); 2]> {
    let sp = spacing.max(2);
    let (u0, u1) = (u0.min(u1), u0.max(u1));
    let (v0, v1) = (v0.min(v1), v0.max(v1));
    let mut out = Vec::new();
    let mut c = (u0 + v0).div_euclid(sp) * sp;
    while c <= u1 + v1 {
        let (lo, hi) = ((c - v1).max(u0), (c - v0).min(u1));
        if lo < hi {
            out.push([(lo, c - lo), (hi, c - hi)]);
        }
        c += sp;
    }
    out
}

/// Hatches the rectangles `cells` (data coordinates, opposite corners) of `chart`.
fn draw_hatch<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    cells: &[[(f64, f64); 2]],
    color: RGBColor,
    m: Metrics,
) -> DrawResult<DB> {
    let area = chart.plotting_area().strip_coord_spec();
    let base = area.get_base_pixel();
    let sp = m.px(9.0) as i32;
    for [a, b] in cells {
        let (pa, pb) = (chart.backend_coord(a), chart.backend_coord(b));
        let rect = (pa.0 - base.0, pa.1 - base.1, pb.0 - base.0, pb.1 - base.1);
        for seg in hatch_segments(rect, sp) {
            area.draw(&PathElement::new(seg.to_vec(), color.stroke_width(1)))?;
        }
    }
    Ok(())
}

fn draw_region_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &RegionMap,
    raster: bool,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let m = Metrics::for_cell(w, h, raster);
    // One caption per line of the title: the first at 20 px, the others (the parameter
    // values) at 16 px, broken where too wide.
    let body = if map.title.trim().is_empty() {
        root.clone()
    } else {
        let t = root.margin(m.px(6.0) as i32, 0, 0, 0);
        draw_titles(&t, &map.title, (m.px(20.0), m.px(16.0)), m)?
    };
    let body = body.margin(
        m.px(6.0) as i32,
        m.px(6.0) as i32,
        m.px(6.0) as i32,
        m.px(10.0) as i32,
    );

    // Legend entries: regions present (in index order), the hatch, then labelled curves.
    let mut present = vec![false; map.regions.len()];
    for &c in &map.cells {
        present[c] = true;
    }
    let regions: Vec<usize> = (0..map.regions.len()).filter(|&r| present[r]).collect();
    let hatch = map.hatch.as_ref().filter(|h| h.cells.iter().any(|&b| b));
    let hatch_label = hatch.map(|h| h.label.as_str()).filter(|l| !l.is_empty());
    let outline = map.outline.as_ref().filter(|h| h.cells.iter().any(|&b| b));
    let outline_label = outline.map(|h| h.label.as_str()).filter(|l| !l.is_empty());
    let names = regions
        .iter()
        .map(|&r| map.regions[r].0.as_str())
        .chain(hatch_label)
        .chain(outline_label)
        .chain(map.curves.iter().map(|c| c.label.as_str()));
    let has_legend = !regions.is_empty()
        || hatch_label.is_some()
        || outline_label.is_some()
        || map.curves.iter().any(|c| !c.label.is_empty());
    let legend_w = if has_legend {
        side_legend_width(&body, names, m)?
    } else {
        0
    };
    let (bw, _) = body.dim_in_pixel();
    let (plot_area, legend_area) = body.split_horizontally(bw.saturating_sub(legend_w));

    let x_log = map.x_log && map.x.iter().all(|&v| v > 0.0);
    let ex = if x_log {
        edges_log(&map.x)
    } else {
        edges(&map.x)
    };
    let ey = edges(&map.y);
    let (xr, yr) = (range_of(&ex), range_of(&ey));
    let labels = (map.x_label.as_str(), map.y_label.as_str());
    let mut chart = build_chart(&plot_area, Axis::new(xr, x_log), yr, m, labels)?;
    configure_mesh(&mut chart, &map.x_label, &map.y_label, m, false)?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();

    // Cells, merged into runs of equal region along x.
    let nx = map.x.len();
    let runs = |pick: &dyn Fn(usize) -> Option<usize>| {
        let mut out = Vec::new();
        for j in 0..map.y.len() {
            let mut i0 = 0;
            while i0 < nx {
                let r = pick(j * nx + i0);
                let mut i1 = i0 + 1;
                while i1 < nx && pick(j * nx + i1) == r {
                    i1 += 1;
                }
                if let Some(r) = r {
                    out.push((r, [(ex[i0], ey[j]), (ex[i1], ey[j + 1])]));
                }
                i0 = i1;
            }
        }
        out
    };
    let rects = runs(&|k| Some(map.cells[k]));
    chart.draw_series(
        rects
            .into_iter()
            .map(|(r, c)| Rectangle::new(c, rgb(map.regions[r].1).filled())),
    )?;
    if let Some(h) = hatch {
        let cells: Vec<[(f64, f64); 2]> = runs(&|k| h.cells[k].then_some(0))
            .into_iter()
            .map(|r| r.1)
            .collect();
        draw_hatch(&chart, &cells, rgb(h.color), m)?;
    }
    if let Some(o) = outline {
        // The outline of the set of marked cells (a lone cell framed, a block of cells by
        // its boundary only), so the region colours inside stay visible.
        let style = rgb(o.color).stroke_width(m.px(1.5).max(1.0) as u32);
        chart.draw_series(
            outline_edges(&o.cells, nx, &ex, &ey)
                .into_iter()
                .map(|e| PathElement::new(e.to_vec(), style)),
        )?;
    }

    let view = View {
        x: xr,
        y: yr,
        w: f64::from(pw),
        h: f64::from(ph),
        xlog: x_log,
    };
    let mut occ = Occupancy::new(pw, ph);
    let mut next_color = 0;
    let mut curve_marks = Vec::new();
    for s in &map.curves {
        let color = s.color.map(rgb).unwrap_or_else(|| {
            next_color += 1;
            // Black first: curves sit on coloured cells.
            rgb(CURVE_PALETTE[(next_color - 1) % CURVE_PALETTE.len()])
        });
        let mark = Mark::from(s.style);
        draw_series(&mut chart, &view, &mut occ, &s.x, &s.y, mark, color, "", m)?;
        if !s.label.is_empty() {
            curve_marks.push((s.label.as_str(), mark, color));
        }
    }
    draw_frame(&chart)?;

    if has_legend {
        // Aligned with the top of the plotting area.
        let top = chart.plotting_area().get_base_pixel().1 - legend_area.get_base_pixel().1;
        let entries: Vec<(&str, LegendKey)> = regions
            .iter()
            .map(|&r| {
                let (name, c) = &map.regions[r];
                (name.as_str(), LegendKey::Swatch(rgb(*c)))
            })
            .chain(
                hatch
                    .zip(hatch_label)
                    .map(|(h, l)| (l, LegendKey::Hatch(rgb(h.color)))),
            )
            .chain(
                outline
                    .zip(outline_label)
                    .map(|(h, l)| (l, LegendKey::Outline(rgb(h.color)))),
            )
            .chain(
                curve_marks
                    .into_iter()
                    .map(|(label, mark, color)| (label, LegendKey::Mark(mark, color))),
            )
            .collect();
        draw_side_legend(&legend_area, top, legend_w, &entries, m)?;
    }
    Ok(())
}

/// What a legend entry shows before its label: a region's fill or a series' mark.
#[derive(Clone, Copy)]
enum LegendKey {
    Swatch(RGBColor),
    Hatch(RGBColor),
    Outline(RGBColor),
    Mark(Mark, RGBColor),
}

/// Width of a legend box beside the axes (see [`draw_side_legend`]) holding `labels`.
fn side_legend_width<'l, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: impl Iterator<Item = &'l str>,
    m: Metrics,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    let font = text(m.legend());
    let mut tw = 0u32;
    for l in labels {
        tw = tw.max(area.estimate_text_size(l, &font)?.0);
    }
    Ok((f64::from(tw) + m.px(30.0) + 3.0 * m.px(8.0) + m.px(12.0)) as u32)
}

/// Draws a framed legend, one row per entry, at the left of `area` (which is `legend_w`
/// wide, from [`side_legend_width`]), its top `top` pixels below the top of `area`.
fn draw_side_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    top: i32,
    legend_w: u32,
    entries: &[(&str, LegendKey)],
    m: Metrics,
) -> DrawResult<DB> {
    let font = text(m.legend());
    let (swatch, gap) = (m.px(30.0), m.px(8.0));
    let row_h = (m.legend() * 1.6).round() as i32;
    let x0 = m.px(12.0) as i32;
    let (sw, gp) = (swatch as i32, gap as i32);
    let n = entries.len() as i32;
    let box_w = legend_w as i32 - x0;
    let box_h = n * row_h + 2 * gp;
    area.draw(&Rectangle::new(
        [(x0, top), (x0 + box_w - 1, top + box_h)],
        RGBColor(150, 150, 150).stroke_width(1),
    ))?;
    let label_style = font.pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    ));
    let mut y = top + gp + row_h / 2;
    let sx = x0 + gp;
    let (dash, dgap) = m.dash();
    for &(label, key) in entries {
        match key {
            LegendKey::Swatch(c) => {
                let half = row_h * 3 / 10;
                area.draw(&Rectangle::new(
                    [(sx, y - half), (sx + sw, y + half)],
                    c.filled(),
                ))?;
                area.draw(&Rectangle::new(
                    [(sx, y - half), (sx + sw, y + half)],
                    RGBColor(90, 90, 90).stroke_width(1),
                ))?;
            }
            LegendKey::Hatch(c) => {
                let half = row_h * 3 / 10;
                let rect = (sx, y - half, sx + sw, y + half);
                for seg in hatch_segments(rect, m.px(9.0) as i32) {
                    area.draw(&PathElement::new(seg.to_vec(), c.stroke_width(1)))?;
                }
                area.draw(&Rectangle::new(
                    [(sx, y - half), (sx + sw, y + half)],
                    RGBColor(90, 90, 90).stroke_width(1),
                ))?;
            }
            LegendKey::Outline(c) => {
                let half = row_h * 3 / 10;
                area.draw(&Rectangle::new(
                    [(sx, y - half), (sx + sw, y + half)],
                    c.stroke_width(m.px(2.0).max(1.0) as u32),
                ))?;
            }
            LegendKey::Mark(mark, color) => {
                let style = color.stroke_width(m.line_width());
                match mark {
                    Mark::Line => {
                        area.draw(&PathElement::new(vec![(sx, y), (sx + sw, y)], style))?
                    }
                    Mark::Dashed => area.draw(&DashedPathElement::new(
                        vec![(sx, y), (sx + sw, y)],
                        dash,
                        dgap,
                        style,
                    ))?,
                    Mark::Dot => area.draw(&plotters::element::Circle::new(
                        (sx + sw / 2, y),
                        m.px(3.5) as i32,
                        color.filled(),
                    ))?,
                    Mark::Ring => area.draw(&plotters::element::Circle::new(
                        (sx + sw / 2, y),
                        m.px(3.5) as i32,
                        color.stroke_width(1),
                    ))?,
                }
            }
        }
        area.draw_text(label, &label_style, (sx + sw + gp, y))?;
        y += row_h;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view() -> View {
        View {
            x: (0.0, 10.0),
            y: (0.0, 10.0),
            w: 100.0,
            h: 100.0,
            xlog: false,
        }
    }

    fn px(p: (f64, f64)) -> (i32, i32) {
        let (u, v) = view().pixel(p);
        (u.round() as i32, v.round() as i32)
    }

    #[test]
    fn polylines_break_at_nan_and_clip() {
        let v = view();
        let x = [1.0, 2.0, f64::NAN, 4.0, 5.0, 20.0, 6.0, 7.0];
        let y = [1.0, 2.0, 3.0, 4.0, 5.0, 5.0, 5.0, 5.0];
        let runs = v.polylines(&x, &y, &px);
        assert_eq!(runs.len(), 3, "{runs:?}");
        assert_eq!(runs[0], vec![(1.0, 1.0), (2.0, 2.0)]);
        assert_eq!(runs[1], vec![(4.0, 4.0), (5.0, 5.0), (10.0, 5.0)]);
        assert_eq!(runs[2], vec![(10.0, 5.0), (6.0, 5.0), (7.0, 5.0)]);
    }

    #[test]
    fn polylines_thin_dense_lines_but_keep_ends() {
        let v = view();
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| 10.0 * i as f64 / (n - 1) as f64).collect();
        let y: Vec<f64> = x.iter().map(|t| 5.0 + 4.0 * t.sin()).collect();
        let runs = v.polylines(&x, &y, &px);
        assert_eq!(runs.len(), 1);
        let r = &runs[0];
        assert!(r.len() < 1000, "{} points kept", r.len());
        assert_eq!(r[0], (x[0], y[0]));
        assert_eq!(*r.last().unwrap(), (x[n - 1], y[n - 1]));
        assert!(r.windows(2).all(|w| px(w[0]) != px(w[1])));
    }

    #[test]
    fn ranges_are_never_degenerate() {
        assert_eq!(sanitize((1.0, 1.0)), (0.9, 1.1));
        assert_eq!(sanitize((0.0, 0.0)), (-1.0, 1.0));
        assert_eq!(sanitize((2.0, 1.0)), (1.0, 2.0));
        assert_eq!(sanitize((f64::NAN, 1.0)), (0.0, 1.0));
        assert_eq!(sanitize((-f64::MAX, f64::MAX)), (0.0, 1.0));
        assert_eq!(Extent::empty().to_range(0.05), (0.0, 1.0));
    }

    #[test]
    fn equal_aspect_matches_pixel_scale() {
        let (xr, yr) = equalize((-1.0, 1.0), (-1.0, 1.0), 400, 200);
        let ux = (xr.1 - xr.0) / 400.0;
        let uy = (yr.1 - yr.0) / 200.0;
        assert!((ux - uy).abs() < 1e-12);
        assert!(xr.0 <= -1.0 && xr.1 >= 1.0 && yr.0 <= -1.0 && yr.1 >= 1.0);
    }

    #[test]
    fn tick_labels_are_short_and_exact() {
        assert_eq!(format_tick(-0.0001, TickFormat::Fixed(1)), "0.0");
        assert_eq!(format_tick(-1.5, TickFormat::Fixed(1)), "\u{2212}1.5");
        assert_eq!(
            tick_format(Axis::linear((0.0, 20.0)), 5),
            TickFormat::Fixed(0)
        );
        assert_eq!(
            tick_format(Axis::linear((-1.0, 1.0)), 5),
            TickFormat::Fixed(1)
        );
        assert_eq!(
            tick_format(Axis::linear((0.0, 0.4)), 5),
            TickFormat::Fixed(1)
        );
        assert!(matches!(
            tick_format(Axis::linear((0.0, 1e8)), 5),
            TickFormat::Sci(_)
        ));
        assert!(matches!(
            tick_format(Axis::linear((0.0, 1e-5)), 5),
            TickFormat::Sci(_)
        ));
        let f = tick_format(Axis::linear((-1e307, 1e307)), 5);
        assert!(tick_values(Axis::linear((-1e307, 1e307)), 5)
            .iter()
            .all(|&v| format_tick(v, f).len() < 12));
    }

    #[test]
    fn edges_from_centres() {
        assert_eq!(edges(&[0.0, 1.0, 2.0]), vec![-0.5, 0.5, 1.5, 2.5]);
        assert_eq!(edges(&[]), vec![0.0, 1.0]);
        assert_eq!(edges(&[2.0]).len(), 2);
    }

    #[test]
    fn log_ticks_are_one_two_five_and_inside() {
        // A decade and a bit: 1-2-3-5 fits in 10 ticks.
        assert_eq!(
            log_ticks(0.08, 2.1, 10),
            Some(vec![0.1, 0.2, 0.3, 0.5, 1.0, 2.0])
        );
        // Room for five only: 1-2-5.
        assert_eq!(log_ticks(0.08, 2.1, 5), Some(vec![0.1, 0.2, 0.5, 1.0, 2.0]));
        // Five decades with room for five ticks: the decades only.
        assert_eq!(
            log_ticks(1e-3, 1e2, 6),
            Some(vec![1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0])
        );
        // Half a decade: too few log ticks (linear ones serve).
        assert_eq!(log_ticks(2.0, 3.0, 10), None);
        // Room for three over a decade and a half: the two decades in it, not linear
        // ticks (which left 1 and 2 alone on Fig. 9's quick composite).
        assert_eq!(log_ticks(0.0846, 2.36, 3), Some(vec![0.1, 1.0]));
        let a = Axis::new((0.1, 10.0), true);
        assert!(a.log);
        assert_eq!(tick_format(a, 10), TickFormat::Shortest);
        let labels: Vec<String> = tick_values(a, 10)
            .iter()
            .map(|&v| format_tick(v, TickFormat::Shortest))
            .collect();
        assert_eq!(
            labels,
            ["0.1", "0.2", "0.3", "0.5", "1", "2", "3", "5", "10"]
        );
        // A non-positive range cannot be logarithmic.
        assert!(!Axis::new((0.0, 10.0), true).log);
    }

    #[test]
    fn log_axis_maps_decades_evenly() {
        let a = Axis::new((0.1, 10.0), true);
        assert_eq!(a.map(&0.1, (0, 200)), 0);
        assert_eq!(a.map(&1.0, (0, 200)), 100);
        assert_eq!(a.map(&10.0, (0, 200)), 200);
        // Clipping in the log coordinate: the segment from 0.01 to 1 enters at 0.1.
        let v = View {
            x: (0.1, 10.0),
            y: (0.0, 1.0),
            w: 200.0,
            h: 100.0,
            xlog: true,
        };
        let (c0, c1) = v.clip((0.01, 0.0), (1.0, 1.0)).unwrap();
        assert!(
            (c0.0 - 0.1).abs() < 1e-12 && (c0.1 - 0.5).abs() < 1e-12,
            "{c0:?}"
        );
        assert_eq!(c1, (1.0, 1.0));
        assert_eq!(v.pixel((1.0, 1.0)), (100.0, 0.0));
    }

    #[test]
    fn hatch_lines_stay_in_the_cell_and_join_across_cells() {
        let sp = 9;
        for rect in [(0, 0, 30, 20), (30, 0, 61, 20), (5, 7, 6, 8)] {
            for [a, b] in hatch_segments(rect, sp) {
                for p in [a, b] {
                    assert!(p.0 >= rect.0 && p.0 <= rect.2, "{p:?} in {rect:?}");
                    assert!(p.1 >= rect.1 && p.1 <= rect.3, "{p:?} in {rect:?}");
                    // On the lattice u + v = k sp shared by every cell.
                    assert_eq!((p.0 + p.1).rem_euclid(sp), 0, "{p:?}");
                }
                // Rising to the right at 45 degrees (v grows downwards).
                assert_eq!(b.0 - a.0, a.1 - b.1);
            }
        }
        // A line leaving the first cell at its right edge enters the next one there.
        let left = hatch_segments((0, 0, 30, 20), sp);
        let right = hatch_segments((30, 0, 61, 20), sp);
        for [_, b] in left.iter().filter(|s| s[1].0 == 30) {
            assert!(right.iter().any(|s| s[0] == *b), "{b:?} does not continue");
        }
    }

    #[test]
    fn branches_join_neighbours_only() {
        // Column 1 has one point; a second branch appears in column 2 far above; a jump
        // beyond max_jump and a skipped column both start new pieces.
        let pts = [
            (1.0, 0.4),
            (2.0, 0.35),
            (2.0, 0.9),
            (3.0, 0.3),
            (3.0, 0.85),
            (4.0, 0.0),
            (6.0, 0.25),
        ];
        let (x, y) = trace_branches(&pts, 0.2);
        let s: Vec<String> = x
            .iter()
            .zip(&y)
            .map(|(a, b)| {
                if a.is_nan() {
                    "|".into()
                } else {
                    format!("{a},{b}")
                }
            })
            .collect();
        assert_eq!(
            s.join(" "),
            "1,0.4 2,0.35 3,0.3 | 2,0.9 3,0.85 | 4,0 | 6,0.25 |"
        );
    }

    #[test]
    fn titles_are_broken_to_fit() {
        let title =
            "stick-slip cycle, rigid model, exact friction: Ω = 0.66, μ₀ = 0.054, ζ_t = 0.01";
        let px = 32.0;
        let width = 884;
        assert!(
            text_width(title, px) > width,
            "the test title must be too wide"
        );
        let lines = title_layout(title, (px, px), width);
        assert!(lines.len() >= 2, "{lines:?}");
        for (l, size) in &lines {
            assert!(text_width(l, *size) <= width, "{l:?} is too wide");
            assert_eq!(*size, px, "broken at separators, no need to shrink");
        }
        // Nothing is lost or reordered.
        let joined: Vec<&str> = lines.iter().map(|l| l.0.as_str()).collect();
        assert_eq!(joined.join(" "), title);
        // One unbreakable word wider than the space shrinks instead.
        let lines = title_layout("Wwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwwww", (px, px), 300);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].1 < px && text_width(&lines[0].0, lines[0].1) <= 300);
        // Second and later lines of a title keep their own (smaller) size.
        let lines = title_layout("Map\nζ_t = 0.01", (20.0, 16.0), 500);
        assert_eq!(
            lines,
            [("Map".to_string(), 20.0), ("ζ_t = 0.01".to_string(), 16.0)]
        );
    }

    #[test]
    fn axis_labels_must_state_a_unit() {
        for ok in [
            "",
            "τ = ω_b t (non-dimensional)",
            "relative speed v (m/s)",
            "Ω (drive speed, units of ω_b)",
            "θ' = dθ/dτ (rad per unit τ)",
            "v_rel (non-dimensional, Eq. 17)",
        ] {
            assert!(axis_label_has_unit(ok), "{ok:?}");
        }
        for bad in [
            "τ",
            "μ₀",
            "x / δ, y / δ",
            "f(x)",
            "(m/s)",
            "v ()",
            "v (m/s) speed",
        ] {
            assert!(!axis_label_has_unit(bad), "{bad:?}");
        }
    }

    #[test]
    fn grid_grows_to_fit_panels() {
        assert_eq!(grid((0, 0), 0), (1, 1));
        assert_eq!(grid((1, 2), 5), (3, 2));
        assert_eq!(grid((2, 2), 3), (2, 2));
    }
}

/// The sides of the marked cells `on` (row-major, `nx` columns, cell edges `ex`, `ey`)
/// that border an unmarked cell or the grid's edge: the outline of the marked set.
fn outline_edges(on: &[bool], nx: usize, ex: &[f64], ey: &[f64]) -> Vec<[(f64, f64); 2]> {
    let ny = on.len() / nx.max(1);
    let at = |i: usize, j: usize| on[j * nx + i];
    let mut out = Vec::new();
    for k in (0..on.len()).filter(|&k| on[k]) {
        let (i, j) = (k % nx, k / nx);
        let (x0, x1, y0, y1) = (ex[i], ex[i + 1], ey[j], ey[j + 1]);
        if i == 0 || !at(i - 1, j) {
            out.push([(x0, y0), (x0, y1)]);
        }
        if i + 1 == nx || !at(i + 1, j) {
            out.push([(x1, y0), (x1, y1)]);
        }
        if j == 0 || !at(i, j - 1) {
            out.push([(x0, y0), (x1, y0)]);
        }
        if j + 1 == ny || !at(i, j + 1) {
            out.push([(x0, y1), (x1, y1)]);
        }
    }
    out
}

#[cfg(test)]
mod outline_tests {
    use super::outline_edges;

    /// A lone cell is framed by its four sides; a 2 x 2 block by its 8 boundary sides
    /// (none of the 4 inner ones), on a 3 x 3 grid.
    #[test]
    fn outline_is_the_boundary_of_the_marked_set() {
        let (ex, ey) = ([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 3.0]);
        let mut one = vec![false; 9];
        one[4] = true;
        let e = outline_edges(&one, 3, &ex, &ey);
        assert_eq!(e.len(), 4);
        let block: Vec<bool> = (0..9).map(|k| k % 3 < 2 && k / 3 < 2).collect();
        let e = outline_edges(&block, 3, &ex, &ey);
        assert_eq!(e.len(), 8);
        // No side lies inside the block (x = 1 or y = 1 between 0 and 2 on both sides).
        let inner = |s: &[(f64, f64); 2]| {
            (s[0].0 == 1.0 && s[1].0 == 1.0) || (s[0].1 == 1.0 && s[1].1 == 1.0)
        };
        assert!(!e.iter().any(inner), "{e:?}");
    }
}
