//! The maximum tolerable latency of one configuration as two short tables:
//! from the fitted surface at availabilities that matter, and from the
//! bins (model-free), each with its bounds.

use std::fmt::Write as _;

use crate::tables::{ms, pct0};
use mission_analysis::envelope::EnvelopeReport;
use mission_analysis::surface::{SuccessSurface, SurfaceLimit};

/// Latencies the surface's estimates are searched on.
const TABLE_EPS_POINTS: usize = 201;

/// One cell: `estimate [conservative, optimistic]` in ms ("+": the top of
/// the range; "&lt;": below the first latency; "&ndash;": not reached).
fn cell(est: Option<f64>, censored: bool, lo: Option<f64>, hi: Option<f64>) -> String {
    let bound = |b: Option<f64>| b.map_or_else(|| "&lt;".to_string(), ms);
    match est {
        Some(e) => format!(
            "{}{} [{}, {}]",
            ms(e),
            if censored { "+" } else { "" },
            bound(lo),
            bound(hi)
        ),
        None if hi.is_some() => format!("&lt; [&lt;, {}]", bound(hi)),
        None => "&ndash;".into(),
    }
}

/// A table with `levels` as columns and one row per `(label, cells)`.
fn table(h: &mut String, first: &str, levels: &[f64], rows: &[(String, Vec<String>)]) {
    let _ = write!(h, "<table><tr><th>{first}</th>");
    for l in levels {
        let _ = write!(h, "<th>success &ge; {}</th>", pct0(*l));
    }
    h.push_str("</tr>");
    for (label, cells) in rows {
        let _ = write!(h, "<tr><td>{label}</td>");
        for c in cells {
            let _ = write!(h, "<td>{c}</td>");
        }
        h.push_str("</tr>");
    }
    h.push_str("</table>");
}

/// The availabilities of the fitted table over `(lo, hi)`: the top in steps
/// of 0.01 down to `hi - 0.05`, then steps of 0.05 (a grid design: its own
/// availabilities).
fn table_availabilities(r: &EnvelopeReport) -> Vec<f64> {
    if !r.cells.is_empty() {
        let mut v: Vec<f64> = r.cells.iter().map(|c| c.p_a).collect();
        v.dedup_by(|a, b| a.to_bits() == b.to_bits());
        v.reverse();
        return v;
    }
    let (lo, hi) = r.pa_range;
    let fine = (0..=5).map(|k| hi - 0.01 * f64::from(k));
    let coarse = (2..=20).map(|k| hi - 0.05 * f64::from(k));
    let mut v: Vec<f64> = fine
        .chain(coarse)
        .map(|p| (p * 1e6).round() / 1e6)
        .filter(|&p| p >= lo - 1e-9)
        .collect();
    v.dedup_by(|a, b| a.to_bits() == b.to_bits());
    v
}

/// The fitted table: one row per availability of [`table_availabilities`]
/// where a level's estimate is reached, the levels reached somewhere as
/// columns; the rest in one sentence.
fn surface_table(h: &mut String, r: &EnvelopeReport, s: &SuccessSurface) {
    let levels = &r.settings.levels;
    let rows: Vec<(f64, Vec<SurfaceLimit>)> = table_availabilities(r)
        .into_iter()
        .map(|p_a| (p_a, s.limits_at(p_a, levels, TABLE_EPS_POINTS)))
        .collect();
    let reached = |k: usize| rows.iter().any(|(_, l)| l[k].eps_max_s.is_some());
    let cols: Vec<usize> = (0..levels.len()).filter(|&k| reached(k)).collect();
    let shown: Vec<(String, Vec<String>)> = rows
        .iter()
        .filter(|(_, l)| cols.iter().any(|&k| l[k].eps_max_s.is_some()))
        .map(|(p_a, l)| {
            let cells = cols
                .iter()
                .map(|&k| {
                    cell(
                        l[k].eps_max_s,
                        l[k].censored,
                        l[k].eps_max_lo_s,
                        l[k].eps_max_hi_s,
                    )
                })
                .collect();
            let label = if r.cells.is_empty() {
                format!("{p_a:.2}")
            } else {
                format!("{p_a}")
            };
            (label, cells)
        })
        .collect();
    if shown.is_empty() {
        h.push_str("<p>Fitted surface: no level is reached at any availability.</p>");
        return;
    }
    let col_levels: Vec<f64> = cols.iter().map(|&k| levels[k]).collect();
    h.push_str("<p>From the fitted surface (estimate [bounds from its 95% band]):</p>");
    table(h, "P_A", &col_levels, &shown);
    let never: Vec<String> = (0..levels.len())
        .filter(|k| !cols.contains(k))
        .map(|k| pct0(levels[k]))
        .collect();
    let mut note = String::new();
    if shown.len() < rows.len() {
        note.push_str(if r.cells.is_empty() {
            "At the other availabilities checked (steps of 0.01 over the top 0.05, then of \
             0.05) no level's estimate is reached."
        } else {
            "At the grid's other availabilities no level's estimate is reached."
        });
    }
    if !never.is_empty() {
        let _ = write!(note, " Never reached: {}.", never.join(", "));
    }
    if !note.is_empty() {
        let _ = write!(h, "<p>{}</p>", note.trim_start());
    }
}

/// The binned table: one row per availability band where a level is
/// reached (estimate with Wilson bounds), the levels reached somewhere as
/// columns; the other bands in one sentence.
fn binned_table(h: &mut String, r: &EnvelopeReport) {
    let rows = &r.latency_limits;
    let levels: Vec<f64> = r
        .settings
        .levels
        .iter()
        .copied()
        .filter(|l| {
            rows.iter()
                .any(|x| x.level.to_bits() == l.to_bits() && x.eps_max_s.is_some())
        })
        .collect();
    let mut bands: Vec<(f64, f64)> = rows.iter().map(|x| (x.pa_lo, x.pa_hi)).collect();
    bands.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits());
    let of = |b: (f64, f64)| {
        let key = b.0.to_bits();
        rows.iter().filter(move |x| x.pa_lo.to_bits() == key)
    };
    let reached = |b: &(f64, f64)| of(*b).any(|x| x.eps_max_s.is_some());
    let band_text = |b: &(f64, f64)| {
        if b.1 > b.0 {
            format!("[{:.2}, {:.2})", b.0, b.1)
        } else {
            format!("{}", b.0)
        }
    };
    if levels.is_empty() {
        h.push_str("<p>From the bins: no level is reached in any availability band.</p>");
        return;
    }
    let shown: Vec<(String, Vec<String>)> = bands
        .iter()
        .filter(|b| reached(b))
        .map(|b| {
            let cells = levels
                .iter()
                .map(|l| {
                    of(*b)
                        .find(|x| x.level.to_bits() == l.to_bits())
                        .map_or_else(
                            || "&ndash;".into(),
                            |x| cell(x.eps_max_s, x.censored, x.eps_max_lo_s, x.eps_max_hi_s),
                        )
                })
                .collect();
            (band_text(b), cells)
        })
        .collect();
    h.push_str("<p>From the bins, model-free (estimate [Wilson conservative, optimistic]):</p>");
    table(h, "P_A band", &levels, &shown);
    // Consecutive bands without a level merged into one range.
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for b in bands.iter().filter(|b| !reached(b)) {
        match merged.last_mut() {
            Some(m) if m.1.to_bits() == b.0.to_bits() && b.1 > b.0 => m.1 = b.1,
            _ => merged.push(*b),
        }
    }
    let omitted: Vec<String> = merged.iter().map(band_text).collect();
    if !omitted.is_empty() {
        let _ = write!(
            h,
            "<p>No level is reached at P_A in {} (not listed).</p>",
            omitted.join(", ")
        );
    }
}

/// Both tables of one configuration under its label.
pub(super) fn latency_tables(h: &mut String, label: &str, r: &EnvelopeReport) {
    let _ = write!(h, "<h3>{label}</h3>");
    if let Some(s) = &r.surface {
        surface_table(h, r, s);
    }
    binned_table(h, r);
}
