//! Heatmaps of a gridded field over `(eps, P_A)` ([`heatmap`],
//! [`heatmap_layered`]): cells coloured by value ([`MapKind`] chooses the
//! scale), sparse cells crossed out, labelled marching-squares contour
//! lines (with the contours of a band's lower and upper surfaces) and a
//! colour bar.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::scale::{colour, default_levels, level_label, value_range};
use super::{Chart, Field, PlotError, Segment, draw_err, ensure_font, marching_squares};

/// Figure size (pixels) of the heatmaps.
const SIZE: (u32, u32) = (900, 650);

/// Which quantity a heatmap shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapKind {
    /// Success rate (%), viridis, 0..100.
    SuccessPercent,
    /// Mean completion time (s) of successful runs, viridis over its range.
    CompletionTime,
    /// A difference (percentage points), diverging blue-white-red, symmetric.
    DifferencePoints,
    /// The width of an interval (percentage points), viridis from 0.
    WidthPoints,
}

/// What a heatmap may draw over its cells.
#[derive(Debug, Clone, Copy, Default)]
pub struct MapLayers<'a> {
    /// The lower and upper surfaces of a band: their contours at the map's
    /// levels are drawn as thin white lines on either side of each contour.
    pub bands: Option<(&'a Field, &'a Field)>,
    /// What a crossed-out cell means (printed under the map when a cell is
    /// sparse), e.g. `"crossed out: fewer than 20 runs"`.
    pub sparse_label: &'a str,
}

/// Draws `field` as a heatmap over (eps, P_A) with a colour bar and
/// labelled marching-squares contour lines into `stem.png` and `stem.svg`.
/// `title` heads the figure; `note` (e.g. "test double") is printed under it
/// when not empty.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn heatmap(
    stem: &Path,
    field: &Field,
    kind: MapKind,
    title: &str,
    note: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    heatmap_layered(stem, field, kind, (title, note), &MapLayers::default())
}

/// [`heatmap`] with `layers` drawn over the cells; `(title, note)` as
/// there.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn heatmap_layered(
    stem: &Path,
    field: &Field,
    kind: MapKind,
    (title, note): (&str, &str),
    layers: &MapLayers<'_>,
) -> Result<Vec<PathBuf>, PlotError> {
    let range = value_range(field, kind);
    let levels = default_levels(kind, range);
    let n_eps = field.eps_edges_s.len().saturating_sub(1);
    let n_pa = field.pa_edges.len().saturating_sub(1);
    if n_eps == 0 || n_pa == 0 || field.values.len() != n_eps * n_pa {
        return Err(PlotError::Draw {
            path: stem.to_path_buf(),
            message: "empty or malformed field".into(),
        });
    }
    let xs = Field::centres(&field.eps_edges_s);
    let ys = Field::centres(&field.pa_edges);
    let contours: Vec<(f64, Vec<Segment>)> = levels
        .iter()
        .map(|&l| (l, marching_squares(&xs, &ys, &field.values, l)))
        .collect();
    let band_contours: Vec<Segment> = layers
        .bands
        .filter(|(lo, hi)| {
            lo.values.len() == field.values.len() && hi.values.len() == lo.values.len()
        })
        .map(|(lo, hi)| {
            levels
                .iter()
                .flat_map(|&l| {
                    let mut v = marching_squares(&xs, &ys, &lo.values, l);
                    v.extend(marching_squares(&xs, &ys, &hi.values, l));
                    v
                })
                .collect()
        })
        .unwrap_or_default();
    let sparse_label = if (0..field.values.len()).any(|k| field.is_sparse(k)) {
        layers.sparse_label
    } else {
        ""
    };
    let map = Map {
        field,
        kind,
        title,
        note,
        sparse_label,
        range,
        contours,
        band_contours,
        n_eps,
        n_pa,
        x: (field.eps_edges_s[0], field.eps_edges_s[n_eps]),
        y: (field.pa_edges[0], field.pa_edges[n_pa]),
    };
    ensure_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let area = BitMapBackend::new(&png, SIZE).into_drawing_area();
        draw(&area, &map).map_err(draw_err(&png))?;
        area.present().map_err(draw_err(&png))?;
    }
    {
        let area = SVGBackend::new(&svg, SIZE).into_drawing_area();
        draw(&area, &map).map_err(draw_err(&svg))?;
        area.present().map_err(draw_err(&svg))?;
    }
    Ok(vec![png, svg])
}

/// What [`draw`] needs besides the drawing area: the field, checked and
/// prepared by [`heatmap`].
struct Map<'a> {
    /// The field.
    field: &'a Field,
    /// The quantity it shows.
    kind: MapKind,
    /// The figure's title.
    title: &'a str,
    /// A note printed in red at the bottom when not empty.
    note: &'a str,
    /// What crossed-out cells mean, printed at the bottom (empty: none).
    sparse_label: &'a str,
    /// The colour range ([`value_range`]).
    range: (f64, f64),
    /// The contour levels and their segments.
    contours: Vec<(f64, Vec<Segment>)>,
    /// The contours of the band's surfaces.
    band_contours: Vec<Segment>,
    /// Number of latency cells.
    n_eps: usize,
    /// Number of availability cells.
    n_pa: usize,
    /// The latency axis, s.
    x: (f64, f64),
    /// The availability axis.
    y: (f64, f64),
}

/// A drawing error as text.
fn err(x: &dyn std::fmt::Display) -> String {
    x.to_string()
}

/// The whole figure: the map with its contours on the left, the colour bar
/// on the right, the note at the bottom.
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, m: &Map<'_>) -> Result<(), String> {
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let (main, bar) = root.split_horizontally(SIZE.0 - 130);
    let mut chart = map_chart(&main, m)?;
    draw_cells(&mut chart, m)?;
    chart
        .draw_series(
            m.band_contours
                .iter()
                .map(|s| PathElement::new(vec![s[0], s[1]], WHITE.mix(0.9).stroke_width(1))),
        )
        .map_err(|x| err(&x))?;
    for (level, segs) in &m.contours {
        draw_contour(&mut chart, m, *level, segs)?;
    }
    let bottom = i32::try_from(SIZE.1).unwrap_or(650) - 20;
    if !m.note.is_empty() {
        root.draw(&Text::new(
            m.note.to_string(),
            (10, bottom),
            ("sans-serif", 15).into_font().color(&RED),
        ))
        .map_err(|x| err(&x))?;
    }
    if !m.sparse_label.is_empty() {
        root.draw(&Text::new(
            m.sparse_label.to_string(),
            (if m.note.is_empty() { 10 } else { 540 }, bottom),
            ("sans-serif", 14).into_font().color(&RGBColor(60, 60, 60)),
        ))
        .map_err(|x| err(&x))?;
    }
    colour_bar(&bar, m.kind, m.range)
}

/// The map's chart (availability against latency) with its axes drawn and
/// no mesh.
fn map_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    m: &Map<'_>,
) -> Result<Chart<'a, DB>, String> {
    let ((x0, x1), (y0, y1)) = (m.x, m.y);
    let mut chart = ChartBuilder::on(area)
        .caption(m.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("One-way latency eps (s)")
        .y_desc("Availability P_A")
        .x_label_formatter(&|v| format!("{v:.3}"))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(|x| err(&x))?;
    Ok(chart)
}

/// One rectangle per cell, coloured by its value (light grey for no data).
fn draw_cells<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, m: &Map<'_>) -> Result<(), String> {
    let (field, kind, range, n_eps) = (m.field, m.kind, m.range, m.n_eps);
    chart
        .draw_series(
            (0..m.n_pa)
                .flat_map(|i| (0..n_eps).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let v = field.values[i * n_eps + j];
                    let c = if v.is_finite() {
                        colour(kind, (v - range.0) / (range.1 - range.0)).filled()
                    } else {
                        RGBColor(225, 225, 225).filled()
                    };
                    Rectangle::new(
                        [
                            (field.eps_edges_s[j], field.pa_edges[i]),
                            (field.eps_edges_s[j + 1], field.pa_edges[i + 1]),
                        ],
                        c,
                    )
                }),
        )
        .map_err(|x| err(&x))?;
    let crossed = (0..m.n_pa)
        .flat_map(|i| (0..n_eps).map(move |j| (i, j)))
        .filter(|&(i, j)| field.is_sparse(i * n_eps + j))
        .flat_map(|(i, j)| {
            let (x0, x1) = (field.eps_edges_s[j], field.eps_edges_s[j + 1]);
            let (y0, y1) = (field.pa_edges[i], field.pa_edges[i + 1]);
            [[(x0, y0), (x1, y1)], [(x0, y1), (x1, y0)]]
        });
    chart
        .draw_series(
            crossed.map(|s| {
                PathElement::new(s.to_vec(), RGBColor(40, 40, 40).mix(0.55).stroke_width(1))
            }),
        )
        .map_err(|x| err(&x))?;
    Ok(())
}

/// The contour at `level`: its segments in black, and its label on a light
/// box at the segment nearest the contour's median point.
fn draw_contour<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    m: &Map<'_>,
    level: f64,
    segs: &[Segment],
) -> Result<(), String> {
    let ((x0, x1), (y0, y1)) = (m.x, m.y);
    chart
        .draw_series(
            segs.iter()
                .map(|s| PathElement::new(vec![s[0], s[1]], BLACK.stroke_width(2))),
        )
        .map_err(|x| err(&x))?;
    if segs.is_empty() {
        return Ok(());
    }
    let mut mids: Vec<(f64, f64)> = segs
        .iter()
        .map(|s| (0.5 * (s[0].0 + s[1].0), 0.5 * (s[0].1 + s[1].1)))
        .collect();
    mids.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mid = mids[mids.len() / 2];
    let style = ("sans-serif", 15).into_font().color(&BLACK);
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [
                (mid.0 - 0.012 * (x1 - x0), mid.1 - 0.012 * (y1 - y0)),
                (mid.0 + 0.045 * (x1 - x0), mid.1 + 0.025 * (y1 - y0)),
            ],
            WHITE.mix(0.75).filled(),
        )))
        .map_err(|x| err(&x))?;
    chart
        .draw_series(std::iter::once(Text::new(
            level_label(m.kind, level),
            mid,
            style,
        )))
        .map_err(|x| err(&x))?;
    Ok(())
}

/// The colour bar of `kind`'s map over `range`, in 100 steps, with its
/// label on the right.
fn colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    kind: MapKind,
    range: (f64, f64),
) -> Result<(), String> {
    let bar_label = match kind {
        MapKind::SuccessPercent => "Mission success rate (%)",
        MapKind::CompletionTime => "Mean completion time (s)",
        MapKind::DifferencePoints => "Difference (percentage points)",
        MapKind::WidthPoints => "Width of the 95% interval (points)",
    };
    let mut cb = ChartBuilder::on(bar)
        .margin_top(45)
        .margin_bottom(62)
        .margin_right(50)
        .y_label_area_size(0)
        .right_y_label_area_size(45)
        .build_cartesian_2d(0.0..1.0, range.0..range.1)
        .map_err(|x| err(&x))?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(bar_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(|x| err(&x))?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let t0 = f64::from(k) / f64::from(steps);
        let t1 = f64::from(k + 1) / f64::from(steps);
        let v0 = range.0 + t0 * (range.1 - range.0);
        let v1 = range.0 + t1 * (range.1 - range.0);
        Rectangle::new(
            [(0.0, v0), (1.0, v1)],
            colour(kind, 0.5 * (t0 + t1)).filled(),
        )
    }))
    .map_err(|x| err(&x))?;
    Ok(())
}
