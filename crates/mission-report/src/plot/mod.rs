//! Figures of a sweep's envelopes (PNG and SVG, with the DejaVu Sans font
//! embedded so that nothing depends on system fonts): heatmaps of a
//! [`Field`] (success rate, completion time, interval widths, differences,
//! a fitted surface) with labelled contour lines ([`marching_squares`]),
//! sparse cells crossed out and a band's contours ([`heatmap_layered`]),
//! the cells of a grid design ([`cell_map`]), the communicability plots
//! with their 95 % bands, the maximum tolerable latency with its bounds
//! ([`latency_limit_plot`]), trajectory figures ([`track_figure`]:
//! overhead and altitude, outcomes marked), and the figure of one flight
//! ([`flight_figure`]: track, altitude, alpha, airspeed, controls and the
//! link mask against time).

/// Draws `$body` (which uses `$root`) into `stem.png` and `stem.svg` and
/// evaluates to both paths.
macro_rules! both {
    ($stem:expr, $size:expr, |$root:ident| $body:block) => {{
        ensure_font()?;
        let png = $stem.with_extension("png");
        let svg = $stem.with_extension("svg");
        {
            let area = BitMapBackend::new(&png, $size).into_drawing_area();
            let $root = &area;
            let r: Result<(), String> = (|| $body)();
            r.map_err(draw_err(&png))?;
            area.present().map_err(draw_err(&png))?;
        }
        {
            let area = SVGBackend::new(&svg, $size).into_drawing_area();
            let $root = &area;
            let r: Result<(), String> = (|| $body)();
            r.map_err(draw_err(&svg))?;
            area.present().map_err(draw_err(&svg))?;
        }
        Ok(vec![png, svg])
    }};
}

mod cells;
mod contour;
mod field;
mod flight;
mod heatmap;
mod limits;
mod lines;
mod margins;
mod outages;
mod scale;
mod scan;
mod trajectory;
mod vulnerability;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

pub use cells::cell_map;
pub use contour::{Segment, marching_squares};
pub use field::Field;
pub use flight::{FlightFrame, flight_figure};
pub use heatmap::{MapKind, MapLayers, heatmap, heatmap_layered};
pub use limits::latency_limit_plot;
pub use lines::communicability_plot;
pub use margins::{LociCurve, margins_figure};
pub use outages::outage_figure;
pub use scan::{ScanMarker, ScanSeries, latency_scan_plot};
pub use trajectory::{Track, track_figure};
pub use vulnerability::vulnerability_figure;

/// An error while drawing a figure.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The embedded font could not be registered.
    #[error("the embedded DejaVu Sans font could not be registered")]
    Font,
    /// Drawing or writing a file failed.
    #[error("{}: {message}", path.display())]
    Draw {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Registers DejaVu Sans as `sans-serif` (once per process).
///
/// # Errors
/// [`PlotError::Font`] if the embedded font is rejected.
pub fn ensure_font() -> Result<(), PlotError> {
    static FONT: OnceLock<bool> = OnceLock::new();
    let ok = *FONT.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// A chart with linear `f64` axes, as the figures draw them.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A function turning a drawing error into [`PlotError::Draw`] naming
/// `path`.
fn draw_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}
