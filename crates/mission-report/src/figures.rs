//! The figures of one configuration's envelopes ([`envelope_figures`]) and
//! the difference maps of two ([`difference_figures`]).

use std::path::Path;

use crate::plot::{
    Field, MapKind, MapLayers, PlotError, cell_map, communicability_plot, heatmap_layered,
    latency_limit_plot, outage_figure,
};
use crate::{Figure, TEST_DOUBLE_NOTE};
use mission_analysis::envelope::{EnvelopeReport, Histogram2d};
use mission_analysis::surface::SuccessSurface;

/// Cells per axis of the fitted surface's maps.
const SURFACE_CELLS: usize = 100;

/// The note a test double's figures carry.
fn note_of(report: &EnvelopeReport) -> &'static str {
    if report.test_double {
        TEST_DOUBLE_NOTE
    } else {
        ""
    }
}

/// What crossed-out cells mean on maps of `min` runs.
fn sparse_label(min: u64, successes: bool) -> String {
    if successes {
        format!("crossed out: fewer than {min} successful runs")
    } else {
        format!("crossed out: fewer than {min} runs")
    }
}

/// One map into `out/name`: `field` of `kind` with `layers`, its title and
/// caption.
fn map(
    out: &Path,
    name: &str,
    (field, kind): (&Field, MapKind),
    (title, caption, note): (&str, String, &str),
    layers: &MapLayers<'_>,
) -> Result<Figure, PlotError> {
    let p = heatmap_layered(&out.join(name), field, kind, (title, note), layers)?;
    Ok(Figure {
        png: p[0].clone(),
        caption,
    })
}

/// The success and completion-time maps of each histogram (sparse bins
/// crossed out) and the Wilson-width map of the finest.
fn histogram_figures(
    out: &Path,
    report: &EnvelopeReport,
    what: &str,
) -> Result<Vec<Figure>, PlotError> {
    let (note, min) = (note_of(report), report.settings.min_bin_count);
    let (runs_label, succ_label) = (sparse_label(min, false), sparse_label(min, true));
    let mut figs = Vec::new();
    for h in &report.histograms {
        let (n, m) = (h.n_eps, h.n_pa);
        let field = Field::success_percent(h).mark_sparse(h, min, false);
        let title = format!("Mission success, {what}, {n}x{m} bins");
        let caption = format!(
            "Success rate over (eps, P_A) at {n}x{m} bins ({:.0} runs per bin expected), contours at 50/80/90/95/99%; crossed out: fewer than {min} runs.",
            report.runs as f64 / (n * m) as f64
        );
        let layers = MapLayers {
            bands: None,
            sparse_label: &runs_label,
        };
        let fig = map(
            out,
            &format!("success-{n}x{m}"),
            (&field, MapKind::SuccessPercent),
            (&title, caption, note),
            &layers,
        )?;
        figs.push(fig);
    }
    for h in &report.histograms {
        let (n, m) = (h.n_eps, h.n_pa);
        let field = Field::completion_time(h).mark_sparse(h, min, true);
        let title = format!("Completion time, {what}, {n}x{m} bins");
        let caption = format!(
            "Mean completion time of successful runs at {n}x{m} bins (grey: no successful run; crossed out: a mean of fewer than {min} runs)."
        );
        let layers = MapLayers {
            bands: None,
            sparse_label: &succ_label,
        };
        figs.push(map(
            out,
            &format!("time-{n}x{m}"),
            (&field, MapKind::CompletionTime),
            (&title, caption, note),
            &layers,
        )?);
    }
    if let Some(h) = report.histograms.iter().max_by_key(|h| h.n_eps * h.n_pa) {
        figs.push(width_figure(out, h, what, note)?);
    }
    Ok(figs)
}

/// The Wilson-width companion of the success map of `h`.
fn width_figure(out: &Path, h: &Histogram2d, what: &str, note: &str) -> Result<Figure, PlotError> {
    let (n, m) = (h.n_eps, h.n_pa);
    let title = format!("Uncertainty of the success map, {what}, {n}x{m} bins");
    let caption = format!(
        "Width of each bin's Wilson 95% interval (percentage points) on the {n}x{m} success map: where it is wide, the map's colour is not to be read to better than that."
    );
    map(
        out,
        &format!("success-width-{n}x{m}"),
        (&Field::wilson_width(h), MapKind::WidthPoints),
        (&title, caption, note),
        &MapLayers::default(),
    )
}

/// Where the surface is worth a closer look: from the lowest availability
/// (on a 0.05 grid) at which it reaches 5 % at some latency to the top, if
/// that is less than 60 % of the range.
fn zoom_range(s: &SuccessSurface) -> Option<(f64, f64)> {
    let (lo, hi) = s.pa_range;
    let grid = s.grid(101, 21);
    let first = grid.iter().find(|p| p.p >= 0.05)?.p_a;
    let start = ((first / 0.05).floor() * 0.05).max(lo);
    (hi - start < 0.6 * (hi - lo) && hi > start).then_some((start, hi))
}

/// One map of the fitted surface over `pa_range` with its band's contours.
fn surface_map(
    out: &Path,
    name: &str,
    s: &SuccessSurface,
    pa_range: (f64, f64),
    (title, note): (&str, &str),
) -> Result<Figure, PlotError> {
    let at = |pick| Field::from_surface_over(s, (SURFACE_CELLS, pa_range), pick);
    let (fit, lo, hi) = (at(|p| p.p), at(|p| p.lo), at(|p| p.hi));
    let caption = format!(
        "Success probability fitted to the runs (penalized logistic regression on {}x{} B-splines, edf {:.1}) over P_A in [{:.2}, {:.2}], contours at 50/80/90/95/99%; thin white lines: the same contours of the band's lower and upper surfaces (pointwise 95%), i.e. where each contour may lie.",
        s.basis.0, s.basis.1, s.edf, pa_range.0, pa_range.1
    );
    let layers = MapLayers {
        bands: Some((&lo, &hi)),
        sparse_label: "",
    };
    map(
        out,
        name,
        (&fit, MapKind::SuccessPercent),
        (title, caption, note),
        &layers,
    )
}

/// The fitted surface with its contours and band (and a close-up where its
/// structure sits in a corner of the design), and the band's width.
fn surface_figures(
    out: &Path,
    s: &SuccessSurface,
    what: &str,
    note: &str,
) -> Result<Vec<Figure>, PlotError> {
    let title = format!("Fitted success surface, {what}");
    let mut figs = vec![surface_map(out, "surface", s, s.pa_range, (&title, note))?];
    if let Some(range) = zoom_range(s) {
        let title = format!("Fitted success surface, close-up, {what}");
        figs.push(surface_map(out, "surface-zoom", s, range, (&title, note))?);
    }
    let at = |pick| Field::from_surface(s, SURFACE_CELLS, pick);
    let (lo, hi) = (at(|p| p.lo), at(|p| p.hi));
    let width = Field {
        values: hi
            .values
            .iter()
            .zip(&lo.values)
            .map(|(h, l)| h - l)
            .collect(),
        ..hi.clone()
    };
    let title = format!("Width of the fitted surface's 95% band, {what}");
    let caption = "Width of the fitted surface's pointwise 95% band (percentage points): narrow where runs are many and the surface is flat, wide on the slopes of the cliff and at the edges of the design.".to_string();
    figs.push(map(
        out,
        "surface-width",
        (&width, MapKind::WidthPoints),
        (&title, caption, note),
        &MapLayers::default(),
    )?);
    Ok(figs)
}

/// The figures of an envelope report into `out`: success and completion
/// time maps per supported resolution with the Wilson-width map of the
/// finest (or, for a grid design, the map of its cells), the fitted
/// surface with its band, the communicability plot (latency intervals of
/// `comm_eps_interval_s`) and the maximum-tolerable-latency plot; `label`
/// names the configuration in the titles.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn envelope_figures(
    out: &Path,
    report: &EnvelopeReport,
    comm_eps_interval_s: f64,
    label: &str,
) -> Result<Vec<Figure>, PlotError> {
    let note = note_of(report);
    let what = format!("{} ({label}, {} runs)", report.mission, report.runs);
    let mut figs = histogram_figures(out, report, &what)?;
    if !report.cells.is_empty() {
        let title = format!("Grid cells, {what}");
        let p = cell_map(&out.join("cells"), &report.cells, &title, note)?;
        figs.push(Figure {
            png: p[0].clone(),
            caption: "Each cell of the grid design: success rate, its Wilson 95% interval and the runs flown there.".into(),
        });
    }
    if let Some(s) = &report.surface {
        figs.extend(surface_figures(out, s, &what, note)?);
    }
    let p = communicability_plot(
        &out.join("communicability"),
        &report.communicability,
        report.tau_msg_s,
        note,
    )?;
    figs.push(Figure {
        png: p[0].clone(),
        caption: format!(
            "Success rate (Wilson 95% bands) and completion time (95% bands of the mean) against P_comm (tau_msg = {:.4} s, bins of {:.2}) per {comm_eps_interval_s:.2} s latency interval; points of 5 runs (5 successful runs for the times) or more.",
            report.tau_msg_s, report.communicability_bin_width
        ),
    });
    let p = latency_limit_plot(
        &out.join("max-latency"),
        &report.latency_limits,
        &report.surface_limits,
        report.eps_range_s.1,
        note,
    )?;
    figs.push(Figure {
        png: p[0].clone(),
        caption: "Largest latency up to which success stays at or above each level: lines and shaded bands from the fitted surface (estimate, and the band's lower and upper surfaces), points and bars per availability band from the bins (estimate, Wilson conservative and optimistic bounds).".into(),
    });
    if let Some(m) = report.link.as_ref().and_then(|l| l.measured.as_ref()) {
        let p = outage_figure(&out.join("link-outages"), m, &report.mission)?;
        figs.push(Figure {
            png: p[0].clone(),
            caption: format!(
                "The measured link's outage lengths: P(outage > d) of its {} outages (P_A flown {:.4}), against the exponential law of the same mean that the paper's Markov link assumes; a measured curve above it at long d is a heavier tail than the Markov model's.",
                m.outages, m.availability
            ),
        });
    }
    Ok(figs)
}

/// The success-rate difference maps `b - a` (percentage points) of two
/// configurations flown on the same samples, per resolution, into `out`;
/// `labels` names `(a, b)`. Bins with fewer than the minimum count in
/// either are crossed out.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn difference_figures(
    out: &Path,
    (a, b): (&EnvelopeReport, &EnvelopeReport),
    labels: (&str, &str),
) -> Result<Vec<Figure>, PlotError> {
    let note = if a.test_double || b.test_double {
        TEST_DOUBLE_NOTE
    } else {
        ""
    };
    let min = a.settings.min_bin_count;
    let sparse = sparse_label(min, false);
    let mut figs = Vec::new();
    for (ha, hb) in a.histograms.iter().zip(&b.histograms) {
        let fa = Field::success_percent(ha).mark_sparse(ha, min, false);
        let fb = Field::success_percent(hb).mark_sparse(hb, min, false);
        let Some(d) = fb.minus(&fa) else {
            continue;
        };
        let (n, m) = (ha.n_eps, ha.n_pa);
        let title = format!("Success, {} minus {}, {n}x{m} bins", labels.1, labels.0);
        let caption = format!(
            "Success-rate difference (percentage points) {} minus {}, same samples, {n}x{m} bins; crossed out: fewer than {min} runs.",
            labels.1, labels.0
        );
        let layers = MapLayers {
            bands: None,
            sparse_label: &sparse,
        };
        figs.push(map(
            out,
            &format!("difference-{n}x{m}"),
            (&d, MapKind::DifferencePoints),
            (&title, caption, note),
            &layers,
        )?);
    }
    Ok(figs)
}
