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
    /// Image size in pixels `(width, height)`.
    pub size: (u32, u32),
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
            size: (1000, 750),
        }
    }
}

/// Writes `fig` to `<stem>.png` and `<stem>.svg` (the suffix is appended, so
/// a stem containing dots is kept whole) and returns both paths.  The parent
/// directory is created if missing.
pub fn save_figure(fig: &Figure, stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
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
}

impl View {
    fn pixel(self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            (x - self.x.0) / (self.x.1 - self.x.0) * self.w,
            (self.y.1 - y) / (self.y.1 - self.y.0) * self.h,
        )
    }
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x.0 && x <= self.x.1 && y >= self.y.0 && y <= self.y.1
    }

    /// Liang–Barsky clipping of the segment `a`–`b` to the view.
    fn clip(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let mut t0: f64 = 0.0;
        let mut t1: f64 = 1.0;
        for (p, q) in [
            (-dx, a.0 - self.x.0),
            (dx, self.x.1 - a.0),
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
        let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
        Some((
            if t0 > 0.0 { at(t0) } else { a },
            if t1 < 1.0 { at(t1) } else { b },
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
        t.titled(&fig.title, text(m.px(22.0)))?
    };
    for (panel, area) in fig.panels.iter().zip(body.split_evenly((rows, cols))) {
        draw_panel(&area, panel, m)?;
    }
    Ok(())
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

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
}

/// Prints a tick value, with a true minus sign and without "-0".
fn format_tick(v: f64, f: TickFormat) -> String {
    let s = match f {
        TickFormat::Fixed(d) => format!("{v:.d$}"),
        TickFormat::Sci(d) => format!("{v:.d$e}"),
    };
    let s = match s.strip_prefix('-') {
        Some(rest) if rest.parse::<f64>() == Ok(0.0) => rest.to_string(),
        _ => s,
    };
    s.replace('-', "\u{2212}")
}

/// The tick values plotters draws for range `r` when asked for `n` labels.
fn tick_values(r: (f64, f64), n: usize) -> Vec<f64> {
    RangedCoordf64::from(r.0..r.1).key_points(n)
}

/// The shortest format that prints every tick value of `r` accurately;
/// scientific for magnitudes of 10⁵ and above or below 10⁻³.
fn tick_format(r: (f64, f64), n: usize) -> TickFormat {
    let ticks = tick_values(r, n);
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
    r: (f64, f64),
    n: usize,
    m: Metrics,
) -> Result<u32, DrawingAreaErrorKind<DB::ErrorType>> {
    let style = text(m.tick());
    let f = tick_format(r, n);
    let mut w = 0;
    for v in tick_values(r, n) {
        w = w.max(area.estimate_text_size(&format_tick(v, f), &style)?.0);
    }
    Ok(w)
}

/// Builds the axes on `area`, with label areas sized to the tick labels and
/// axis descriptions actually drawn.
fn build_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    xr: (f64, f64),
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
    let tick_w = tick_label_width(area, yr, ny, m)?;
    let y_area = f64::from(tick_w) + 18.0 + desc(y_label);
    ChartBuilder::on(area)
        .margin_top(m.px(8.0) as i32)
        .margin_right(m.px(18.0) as i32)
        .margin_left(m.px(4.0) as i32)
        .margin_bottom(m.px(4.0) as i32)
        .x_label_area_size(x_area as i32)
        .y_label_area_size(y_area as i32)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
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
    let (xr, yr) = {
        let area = chart.plotting_area();
        (area.get_x_range(), area.get_y_range())
    };
    let fx = tick_format((xr.start, xr.end), nx);
    let fy = tick_format((yr.start, yr.end), ny);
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
}

impl From<SeriesStyle> for Mark {
    fn from(style: SeriesStyle) -> Self {
        match style {
            SeriesStyle::Line => Mark::Line,
            SeriesStyle::Dashed => Mark::Dashed,
            SeriesStyle::Points => Mark::Dot,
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
    let anno = match mark {
        Mark::Line | Mark::Dashed => {
            let runs = view.polylines(x, y, &px);
            for r in &runs {
                occ.mark_polyline(view, r);
            }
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
            for &p in &pts {
                occ.mark(view.pixel(p));
            }
            let r = m.px(2.5) as i32;
            chart.draw_series(
                pts.into_iter()
                    .map(|p| plotters::element::Circle::new(p, r, color.filled())),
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
        }
    }
    Ok(())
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
        area.titled(&panel.title, text(m.title()))?
    };

    // Automatic ranges from everything that is drawn.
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
    let mut xr = explicit(panel.x_range).unwrap_or_else(|| ex.to_range(0.04));
    let mut yr = explicit(panel.y_range).unwrap_or_else(|| ey.to_range(0.06));

    // A legend outside the axes takes its width off the right of the panel.
    let entry_labels = panel
        .circles
        .iter()
        .map(|c| c.label.as_str())
        .chain(panel.series.iter().map(|s| s.label.as_str()))
        .chain(panel.vlines.iter().map(|v| v.1.as_str()))
        .filter(|l| !l.is_empty());
    let outside = panel.legend_outside && entry_labels.clone().next().is_some();
    let (area, legend_area, legend_w) = if outside {
        let w = side_legend_width(&area, entry_labels, m)?;
        let (aw, _) = area.dim_in_pixel();
        let (a, l) = area.split_horizontally(aw.saturating_sub(w));
        (a, Some(l), w)
    } else {
        (area, None, 0)
    };

    let labels = (panel.x_label.as_str(), panel.y_label.as_str());
    let mut chart = build_chart(&area, xr, yr, m, labels)?;
    if panel.equal_aspect {
        // The new ranges may change the tick label width and so the plotting
        // area: iterate once more on the area actually obtained.
        let (xr0, yr0) = (xr, yr);
        for _ in 0..2 {
            let (pw, ph) = chart.plotting_area().dim_in_pixel();
            (xr, yr) = equalize(xr0, yr0, pw, ph);
            chart = build_chart(&area, xr, yr, m, labels)?;
        }
    }
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    configure_mesh(&mut chart, &panel.x_label, &panel.y_label, m, true)?;

    let view = View {
        x: xr,
        y: yr,
        w: f64::from(pw),
        h: f64::from(ph),
    };
    let mut occ = Occupancy::new(pw, ph);
    let mut next_color = 0;
    // Legend entries; drawn by plotters inside the axes, or by hand beside them.
    let mut legend: Vec<(&str, Mark, RGBColor)> = Vec::new();
    // Labels for plotters' own legend (none when the legend is outside).
    let inside = |l: &str| !outside && !l.is_empty();

    for c in &panel.circles {
        let (cx, cy) = circle_points(c);
        if cx.is_empty() {
            continue;
        }
        let mark = if c.dashed { Mark::Dashed } else { Mark::Line };
        draw_series(
            &mut chart,
            &view,
            &mut occ,
            &cx,
            &cy,
            mark,
            CIRCLE_COLOR,
            if inside(&c.label) { &c.label } else { "" },
            m,
        )?;
        legend.push((&c.label, mark, CIRCLE_COLOR));
    }
    for s in &panel.series {
        let color = s.color.map(rgb).unwrap_or_else(|| {
            next_color += 1;
            rgb(PALETTE[(next_color - 1) % PALETTE.len()])
        });
        let mark = Mark::from(s.style);
        let label = if inside(&s.label) { &s.label } else { "" };
        draw_series(
            &mut chart, &view, &mut occ, &s.x, &s.y, mark, color, label, m,
        )?;
        legend.push((&s.label, mark, color));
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
        draw_series(
            &mut chart,
            &view,
            &mut occ,
            &[*x, *x],
            &[yr.0, yr.1],
            Mark::Dashed,
            color,
            if inside(label) { label } else { "" },
            m,
        )?;
        legend.push((label, Mark::Dashed, color));
    }
    draw_frame(&chart)?;

    legend.retain(|l| !l.0.is_empty());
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
        let pos = legend_position(&area, &labels, &occ, pw, ph, m)?;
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
/// fewest drawn data cells (ties: upper right, upper left, lower right, lower left).
fn legend_position<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: &[&str],
    occ: &Occupancy,
    pw: u32,
    ph: u32,
    m: Metrics,
) -> Result<SeriesLabelPosition, DrawingAreaErrorKind<DB::ErrorType>> {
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
        .map(|(_, pos)| pos)
        .unwrap_or(SeriesLabelPosition::UpperRight);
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

fn draw_region_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &RegionMap,
    raster: bool,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let m = Metrics::for_cell(w, h, raster);
    // One caption per line of the title: the first at 20 px, the others (the parameter
    // values) at 16 px.
    let mut body = if map.title.trim().is_empty() {
        root.clone()
    } else {
        root.margin(m.px(6.0) as i32, 0, 0, 0)
    };
    for (i, line) in map
        .title
        .lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
    {
        let size = if i == 0 { 20.0 } else { 16.0 };
        body = body.titled(line, text(m.px(size)))?;
    }
    let body = body.margin(
        m.px(6.0) as i32,
        m.px(6.0) as i32,
        m.px(6.0) as i32,
        m.px(10.0) as i32,
    );

    // Legend entries: regions present (in index order), then labelled curves.
    let mut present = vec![false; map.regions.len()];
    for &c in &map.cells {
        present[c] = true;
    }
    let regions: Vec<usize> = (0..map.regions.len()).filter(|&r| present[r]).collect();
    let names = regions
        .iter()
        .map(|&r| map.regions[r].0.as_str())
        .chain(map.curves.iter().map(|c| c.label.as_str()));
    let has_legend = !regions.is_empty() || map.curves.iter().any(|c| !c.label.is_empty());
    let legend_w = if has_legend {
        side_legend_width(&body, names, m)?
    } else {
        0
    };
    let (bw, _) = body.dim_in_pixel();
    let (plot_area, legend_area) = body.split_horizontally(bw.saturating_sub(legend_w));

    let (ex, ey) = (edges(&map.x), edges(&map.y));
    let (xr, yr) = (range_of(&ex), range_of(&ey));
    let labels = (map.x_label.as_str(), map.y_label.as_str());
    let mut chart = build_chart(&plot_area, xr, yr, m, labels)?;
    configure_mesh(&mut chart, &map.x_label, &map.y_label, m, false)?;
    let (pw, ph) = chart.plotting_area().dim_in_pixel();

    // Cells, merged into runs of equal region along x.
    let nx = map.x.len();
    let mut rects = Vec::new();
    for (j, row) in map.cells.chunks(nx.max(1)).enumerate().take(map.y.len()) {
        let mut i0 = 0;
        while i0 < row.len() {
            let r = row[i0];
            let mut i1 = i0 + 1;
            while i1 < row.len() && row[i1] == r {
                i1 += 1;
            }
            let fill = rgb(map.regions[r].1).filled();
            rects.push(Rectangle::new([(ex[i0], ey[j]), (ex[i1], ey[j + 1])], fill));
            i0 = i1;
        }
    }
    chart.draw_series(rects)?;

    let view = View {
        x: xr,
        y: yr,
        w: f64::from(pw),
        h: f64::from(ph),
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
        assert_eq!(tick_format((0.0, 20.0), 5), TickFormat::Fixed(0));
        assert_eq!(tick_format((-1.0, 1.0), 5), TickFormat::Fixed(1));
        assert_eq!(tick_format((0.0, 0.4), 5), TickFormat::Fixed(1));
        assert!(matches!(tick_format((0.0, 1e8), 5), TickFormat::Sci(_)));
        assert!(matches!(tick_format((0.0, 1e-5), 5), TickFormat::Sci(_)));
        let f = tick_format((-1e307, 1e307), 5);
        assert!(tick_values((-1e307, 1e307), 5)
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
    fn grid_grows_to_fit_panels() {
        assert_eq!(grid((0, 0), 0), (1, 1));
        assert_eq!(grid((1, 2), 5), (3, 2));
        assert_eq!(grid((2, 2), 3), (2, 2));
    }
}
