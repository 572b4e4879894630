//! A figure of several panels side by side (small multiples: one per user count, say) that
//! share one legend, drawn beside them rather than over the data.

use std::path::Path;

use plotters::prelude::*;

use super::{Chart, encode_png, ensure_font, plot_on, with_suffix};
use crate::output::{OutputError, write_atomic};

/// One entry of the shared legend.
pub struct LegendEntry {
    /// The text.
    pub label: String,
    /// The line's colour.
    pub color: RGBColor,
    /// Whether the line is dashed.
    pub dashed: bool,
}

/// Panels in a grid under one title, the legend on the right.
pub struct Panels {
    /// The figure's title.
    pub title: String,
    /// The panels, row by row (their series' labels are not drawn: the legend is shared).
    pub panels: Vec<Chart>,
    /// Panels per row.
    pub columns: usize,
    /// The shared legend.
    pub legend: Vec<LegendEntry>,
}

const PANEL_W: u32 = 560;
const PANEL_H: u32 = 400;
const LEGEND_W: u32 = 300;
const TITLE_H: u32 = 44;

fn size(p: &Panels) -> (u32, u32) {
    let cols = p.columns.max(1);
    let rows = p.panels.len().div_ceil(cols).max(1);
    (
        PANEL_W * cols as u32 + LEGEND_W,
        PANEL_H * rows as u32 + TITLE_H,
    )
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    p: &Panels,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (w, _) = size(p);
    let (top, body) = root.split_vertically(TITLE_H);
    top.titled(&p.title, ("sans-serif", 24))
        .map_err(|e| e.to_string())?;
    let (grid, legend) = body.split_horizontally(w - LEGEND_W);
    let cols = p.columns.max(1);
    let rows = p.panels.len().div_ceil(cols).max(1);
    for (area, chart) in grid.split_evenly((rows, cols)).iter().zip(&p.panels) {
        plot_on(area, chart, false, 18)?;
    }
    for (i, e) in p.legend.iter().enumerate() {
        let y = 30 + 26 * i as i32;
        let style = e.color.stroke_width(3);
        let segments: Vec<(i32, i32)> = if e.dashed {
            vec![(10, 20), (26, 36)]
        } else {
            vec![(10, 36)]
        };
        for (a, b) in segments {
            legend
                .draw(&PathElement::new(vec![(a, y), (b, y)], style))
                .map_err(|e| e.to_string())?;
        }
        legend
            .draw(&Text::new(e.label.clone(), (44, y - 8), ("sans-serif", 15)))
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Draws `p` to `stem.png` and `stem.svg`, each written whole.
pub fn save_panels(p: &Panels, stem: &Path) -> Result<(), OutputError> {
    ensure_font();
    let png_path = with_suffix(stem, ".png");
    let fail = |message: String| OutputError::Plot {
        path: png_path.clone(),
        message,
    };
    let (w, h) = size(p);
    let mut pixels = vec![0u8; w as usize * h as usize * 3];
    draw(
        BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area(),
        p,
    )
    .map_err(fail)?;
    let png = encode_png(&pixels, (w, h)).map_err(fail)?;
    let mut svg = String::new();
    draw(
        SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(),
        p,
    )
    .map_err(fail)?;
    write_atomic(&png_path, &png)?;
    write_atomic(&with_suffix(stem, ".svg"), svg.as_bytes())
}
