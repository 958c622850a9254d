//! Shared look of every figure: the embedded font, sizes, colours, and PNG+SVG output.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::dpo::DpoMethod;
use crate::rlhf::Method;
use crate::store::{StoreError, with_atomic_path, write_atomic};

/// DejaVu Sans, shipped in the crate so text renders with no system font libraries.
static FONT: &[u8] = include_bytes!("DejaVuSans.ttf");

/// The family name every figure uses.
pub const FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters (idempotent).
pub fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            plotters::style::register_font(FAMILY, style, FONT)
                .unwrap_or_else(|_| panic!("the embedded DejaVu Sans is a valid font"));
        }
    });
}

/// Colour of the baseline (Pref, DPO, cross-entropy) in every figure.
pub const BASELINE: RGBColor = RGBColor(0x1f, 0x77, 0xb4);
/// Colour of the adaptive method (Ada-Pref, Ada-DPO) in every figure.
pub const ADAPTIVE: RGBColor = RGBColor(0xd6, 0x27, 0x28);

/// A figure that can draw itself on any plotters backend.
pub trait Plot {
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Renders `plot` to `<stem>.png` and `<stem>.svg`, atomically, and returns both paths.
pub fn render_png_svg(stem: &Path, size: (u32, u32), plot: &impl Plot) -> Result<Vec<PathBuf>, StoreError> {
    register_fonts();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    let plot_err = |path: &Path, message: String| StoreError::Plot { path: path.to_path_buf(), message };
    with_atomic_path(&png, |tmp| {
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        plot.draw(&root).map_err(|m| plot_err(&png, m))?;
        root.present().map_err(|e| plot_err(&png, e.to_string()))
    })?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        plot.draw(&root).map_err(|m| plot_err(&svg, m))?;
        root.present().map_err(|e| plot_err(&svg, e.to_string()))?;
    }
    write_atomic(&svg, text.as_bytes())?;
    Ok(vec![png, svg])
}

/// Colour of the quadratic variant (Ada-Pref-Quad, Ada-DPO-Quad) in every figure.
pub const QUADRATIC: RGBColor = RGBColor(0x2c, 0xa0, 0x2c);

/// A compared method, by its name in the frames: a reward-learning loss or a DPO-family loss.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnyMethod {
    /// Robotic control's reward-learning loss.
    Reward(Method),
    /// The language study's loss.
    Dpo(DpoMethod),
}

impl AnyMethod {
    /// The method named `name` ([`Method::as_str`] or [`DpoMethod::as_str`]), if any.
    pub fn parse(name: &str) -> Option<Self> {
        name.parse().map(AnyMethod::Reward).or_else(|_| name.parse().map(AnyMethod::Dpo)).ok()
    }

    /// The paper's name of the method.
    pub fn label(self) -> &'static str {
        match self {
            AnyMethod::Reward(Method::Pref) => "Pref",
            AnyMethod::Reward(Method::AdaPref) => "Ada-Pref",
            AnyMethod::Reward(Method::AdaPrefQuad) => "Ada-Pref-Quad",
            AnyMethod::Dpo(DpoMethod::Dpo) => "DPO",
            AnyMethod::Dpo(DpoMethod::Robust) => "Robust DPO",
            AnyMethod::Dpo(DpoMethod::Ipo) => "IPO",
            AnyMethod::Dpo(DpoMethod::Slic) => "SLiC-HF",
            AnyMethod::Dpo(DpoMethod::AdaDpo) => "Ada-DPO",
            AnyMethod::Dpo(DpoMethod::AdaDpoQuad) => "Ada-DPO-Quad",
        }
    }

    /// Its colour: baselines blue, the adaptive loss red, its quadratic variant green, the
    /// other DPO-family losses grey.
    pub fn colour(self) -> RGBColor {
        match self {
            AnyMethod::Reward(Method::Pref) | AnyMethod::Dpo(DpoMethod::Dpo) => BASELINE,
            AnyMethod::Reward(Method::AdaPref) | AnyMethod::Dpo(DpoMethod::AdaDpo) => ADAPTIVE,
            AnyMethod::Reward(Method::AdaPrefQuad) | AnyMethod::Dpo(DpoMethod::AdaDpoQuad) => QUADRATIC,
            AnyMethod::Dpo(DpoMethod::Robust | DpoMethod::Ipo | DpoMethod::Slic) => OTHER,
        }
    }
}

/// Colour of anything that is not one of the compared methods.
pub const OTHER: RGBColor = RGBColor(0x7f, 0x7f, 0x7f);

/// The colour of a method by its name in the frames ([`AnyMethod::colour`]); Figure 1's
/// `cross-entropy` curve is the baseline's; anything else grey.
pub fn method_colour(method: &str) -> RGBColor {
    match AnyMethod::parse(method) {
        Some(m) => m.colour(),
        None if method == "cross-entropy" => BASELINE,
        None => OTHER,
    }
}

/// The paper's name of a method given by its name in the frames ([`AnyMethod::label`]);
/// anything else as it is.
pub fn method_label(method: &str) -> &str {
    match AnyMethod::parse(method) {
        Some(m) => m.label(),
        None => method,
    }
}

/// The axes of a learning-curve panel: evaluation return against timesteps from 0 to `x_max`,
/// `y` padded by 5% of its span, x labels by `x_label` (e.g. `1.5M`, `300k`).
pub fn return_curves_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: &str,
    x_max: f64,
    (y0, y1): (f64, f64),
    x_label: &dyn Fn(&f64) -> String,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let pad = 0.05 * (y1 - y0).max(1.0);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_max, (y0 - pad)..(y1 + pad))
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("timesteps")
        .y_desc("evaluation return")
        .x_labels(6)
        .x_label_formatter(x_label)
        .y_label_formatter(&|y| format!("{y:.0}"))
        .light_line_style(WHITE.mix(0.0))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 15))
        .draw()
        .map_err(|x| e(&x))?;
    Ok(chart)
}

// Chart helpers shared by every figure.

/// A plot backend error as text.
pub(crate) fn e<T: std::fmt::Display>(x: T) -> String {
    x.to_string()
}

pub(crate) fn mesh<'a, DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    x: &str,
    y: &str,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x)
        .y_desc(y)
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .light_line_style(WHITE.mix(0.0))
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 14))
        .draw()
        .map_err(e)
}

pub(crate) fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<
        'a,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    pos: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .label_font((FAMILY, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .position(pos)
        .draw()
        .map_err(e)
}

/// A tick label with as many decimals as its magnitude needs.
fn tick(v: &f64) -> String {
    let a = v.abs();
    let s = if a >= 100.0 || a == 0.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    };
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s }
}

/// Splits `text` into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}

pub(crate) fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = 0.06 * (hi - lo).max(1e-9);
    (lo - pad, hi + pad)
}

/// Draws a caption line at the bottom of `root` and returns the area above it.
pub(crate) fn with_footer<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    footer: &str,
) -> Result<DrawingArea<DB, Shift>, String> {
    root.fill(&WHITE).map_err(e)?;
    let (w, h) = root.dim_in_pixel();
    let (top, rest) = root.split_vertically(34);
    top.draw_text(title, &(FAMILY, 20).into_font().color(&BLACK), (12, 8)).map_err(e)?;
    let lines = wrap(footer, (w as usize).saturating_sub(24) / 7);
    let foot_h = 8 + 17 * lines.len() as u32;
    let (body, foot) = rest.split_vertically(h.saturating_sub(34 + foot_h));
    for (i, line) in lines.iter().enumerate() {
        let y = 4 + 17 * i as i32;
        foot.draw_text(line, &(FAMILY, 13).into_font().color(&BLACK.mix(0.75)), (12, y)).map_err(e)?;
    }
    Ok(body)
}

/// The τ histogram of Figures 4, 5 and 7: the share of pairs in each of 30 equal bins of
/// `bins_over`, drawn on the x range `x_range`, coloured as `method`, with vertical lines at
/// `bounds` (τ0, τmax) and their legend when given.
pub(crate) fn tau_histogram<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    taus: &[f64],
    bins_over: (f64, f64),
    x_range: (f64, f64),
    marks: &[(f64, &str)],
    method: &str,
) -> Result<(), String> {
    let nb = 30;
    let (lo, hi) = bins_over;
    let w = (hi - lo) / nb as f64;
    let mut counts = vec![0usize; nb];
    for &t in taus {
        counts[(((t - lo) / w) as usize).min(nb - 1)] += 1;
    }
    let share: Vec<f64> = counts.iter().map(|&c| c as f64 / taus.len().max(1) as f64).collect();
    let ymax = share.iter().copied().fold(0.0, f64::max).max(1e-3) * 1.08;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("τ of {}", method_label(method)), (FAMILY, 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x_range.0..x_range.1, 0.0..ymax)
        .map_err(e)?;
    mesh(&mut chart, "τ", "share of pairs")?;
    let c = method_colour(method);
    chart
        .draw_series(share.iter().enumerate().map(|(i, &s)| {
            let x = lo + i as f64 * w;
            Rectangle::new([(x, 0.0), (x + w, s)], c.mix(0.7).filled())
        }))
        .map_err(e)?;
    if !marks.is_empty() {
        for &(x, name) in marks {
            chart
                .draw_series(LineSeries::new([(x, 0.0), (x, ymax)], BLACK.mix(0.6).stroke_width(1)))
                .map_err(e)?
                .label(format!("{name} = {x}"))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 22, y)], BLACK.mix(0.6)));
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    Ok(())
}
