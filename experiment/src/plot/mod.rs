//! Plots, as PNG and SVG, drawn with plotters and the bundled DejaVu Sans font (so a machine
//! without fonts draws the same pictures).

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
pub use plotters::style::RGBColor as Rgb;

use crate::output::{Listing, OutputError, write_atomic};

pub mod panels;

static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

fn ensure_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        // The bundled font is valid; if registration failed, text would be missing, not wrong.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One line of a chart.
pub struct Series {
    /// Legend label; empty for none.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// The colour.
    pub color: RGBColor,
    /// Stroke width, px.
    pub width: u32,
    /// Error bars `(x, low, high)`, drawn if not empty.
    pub error_bars: Vec<(f64, f64, f64)>,
    /// Drawn dashed (a second policy beside the solid first).
    pub dashed: bool,
}

/// A chart: title, axis labels, ranges and lines.
pub struct Chart {
    /// Title.
    pub title: String,
    /// The x axis' label.
    pub x_label: String,
    /// The y axis' label.
    pub y_label: String,
    /// The x range.
    pub x_range: (f64, f64),
    /// The y range.
    pub y_range: (f64, f64),
    /// The lines.
    pub series: Vec<Series>,
    /// Whether both axes share a scale (maps).
    pub square: bool,
}

/// Background lines (users).
pub const LIGHT_GREY: RGBColor = RGBColor(190, 190, 190);

/// A palette that stays readable on white.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, chart: &Chart) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    plot_on(&root, chart, true, 22)?;
    root.present().map_err(|e| e.to_string())
}

/// A tick label a reader can take in: `2·10⁹` for 2000000000, `5·10⁻⁴` for 0.0005, and the
/// shortest plain form otherwise (`0.15`, not `0.15000000000000002`).
pub fn tick(v: f64) -> String {
    const SUPER: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let a = v.abs();
    if v == 0.0 || (1e-3..1e4).contains(&a) {
        let s = format!("{:.4}", v);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        return if s == "-0" {
            "0".to_owned()
        } else {
            s.to_owned()
        };
    }
    let exp = a.log10().floor() as i32;
    let mantissa = v / 10f64.powi(exp);
    let digits: String = exp
        .abs()
        .to_string()
        .chars()
        .map(|c| SUPER[c.to_digit(10).unwrap_or(0) as usize])
        .collect();
    let sign = if exp < 0 { "⁻" } else { "" };
    let m = format!("{mantissa:.2}");
    let m = m.trim_end_matches('0').trim_end_matches('.');
    if m == "1" {
        format!("10{sign}{digits}")
    } else {
        format!("{m}·10{sign}{digits}")
    }
}

/// Draws `chart` on `area`: its caption at `title_px`, the mesh with readable ticks, the
/// lines and bars, and its own legend if `legend` (a panel of [`panels`] has the figure's).
pub(crate) fn plot_on<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &Chart,
    legend: bool,
    title_px: u32,
) -> Result<(), String> {
    let pad = |(a, b): (f64, f64)| {
        if (b - a).abs() < 1e-12 {
            (a - 1.0, b + 1.0)
        } else {
            (a, b)
        }
    };
    let (x0, x1) = pad(chart.x_range);
    let (y0, y1) = pad(chart.y_range);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", title_px))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut labelled = false;
    for s in &chart.series {
        let style = ShapeStyle::from(&s.color).stroke_width(s.width);
        let drawn = if s.dashed {
            ctx.draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))
        } else {
            ctx.draw_series(LineSeries::new(s.points.iter().copied(), style))
        }
        .map_err(|e| e.to_string())?;
        if !s.label.is_empty() {
            labelled = true;
            let (color, dashed) = (s.color, s.dashed);
            drawn.label(&s.label).legend(move |(x, y)| {
                let end = if dashed { x + 8 } else { x + 18 };
                PathElement::new(vec![(x, y), (end, y)], color.stroke_width(3))
            });
        }
        if !s.error_bars.is_empty() {
            ctx.draw_series(s.error_bars.iter().map(|&(x, lo, hi)| {
                ErrorBar::new_vertical(x, lo, (lo + hi) / 2.0, hi, s.color.filled(), 8)
            }))
            .map_err(|e| e.to_string())?;
            ctx.draw_series(
                s.points
                    .iter()
                    .map(|&p| Circle::new(p, 3, s.color.filled())),
            )
            .map_err(|e| e.to_string())?;
        }
    }
    if labelled && legend {
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A chart's size in pixels.
fn size(chart: &Chart) -> (u32, u32) {
    if chart.square {
        (900, 860)
    } else {
        (1000, 620)
    }
}

/// Draws `chart` into an RGB buffer: its pixels, row by row, and `(width, height)`.
pub fn rgb(chart: &Chart) -> Result<(Vec<u8>, (u32, u32)), String> {
    ensure_font();
    let (w, h) = size(chart);
    let mut pixels = vec![0u8; w as usize * h as usize * 3];
    draw(
        BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area(),
        chart,
    )?;
    Ok((pixels, (w, h)))
}

/// RGB pixels, row by row, as PNG bytes.
pub(crate) fn encode_png(pixels: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut png = std::io::Cursor::new(Vec::new());
    image::write_buffer_with_format(
        &mut png,
        pixels,
        w,
        h,
        image::ColorType::Rgb8,
        image::ImageFormat::Png,
    )
    .map_err(|e| e.to_string())?;
    Ok(png.into_inner())
}

/// `chart` as PNG bytes (encoded as plotters encodes a PNG file) and as SVG text.
pub fn render(chart: &Chart) -> Result<(Vec<u8>, String), String> {
    let (pixels, (w, h)) = rgb(chart)?;
    let png = encode_png(&pixels, (w, h))?;
    let mut svg = String::new();
    draw(
        SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(),
        chart,
    )?;
    Ok((png, svg))
}

/// Draws `chart` to `stem.png` and `stem.svg`, each written whole ([`write_atomic`]): an
/// interrupted or failed drawing leaves the files as they were, and a symbolic link in their
/// place is replaced, never written through.
pub fn save(chart: &Chart, stem: &Path) -> Result<(), OutputError> {
    let png = with_suffix(stem, ".png");
    let (png_bytes, svg) = render(chart).map_err(|message| OutputError::Plot {
        path: png.clone(),
        message,
    })?;
    write_atomic(&png, &png_bytes)?;
    write_atomic(&with_suffix(stem, ".svg"), svg.as_bytes())
}

/// `stem` with `suffix` appended to its last component (`a/fig.v2` → `a/fig.v2.png`, where
/// `with_extension` would make `a/fig.png`).
pub fn with_suffix(stem: &Path, suffix: &str) -> std::path::PathBuf {
    let mut name = stem.as_os_str().to_owned();
    name.push(suffix);
    name.into()
}

/// Draws `chart` as `stem.png` and `stem.svg` into `folder`, listed in its manifest first.
pub fn save_in(folder: &mut dyn Listing, stem: &str, chart: &Chart) -> Result<(), OutputError> {
    let png = folder.file(&format!("{stem}.png"))?;
    folder.file(&format!("{stem}.svg"))?;
    let stem = png.with_file_name(stem.rsplit('/').next().unwrap_or(stem));
    save(chart, &stem)
}

/// The range of the values, or `(0, 1)` if there are none.
pub fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
}
