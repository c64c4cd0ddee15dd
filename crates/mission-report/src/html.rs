//! The report's `index.html`.

use std::fmt::Write as _;
use std::path::Path;

use crate::{Figure, LinearMargins, limits_table, tables};
use mission_analysis::envelope::EnvelopeReport;

/// Latencies `(eps_lo_s, eps_hi_s, outcome)` of equal outcome in a scan.
pub type OutcomeRun = (f64, f64, &'static str);

/// The report's answer to "why does latency break the mission": the
/// latency scan's figure, the paragraph drawn from it, the linear margins
/// and the outcome runs per configuration.
#[derive(Debug, Clone)]
pub struct LatencySection {
    /// The scan's figure.
    pub figure: Figure,
    /// Flights that show what it means.
    pub flights: Vec<Figure>,
    /// What the figure shows, in words (every number from the scan).
    pub paragraph: String,
    /// The inner loop's linear margins.
    pub margins: LinearMargins,
    /// Per configuration, the latencies `(eps_lo_s, eps_hi_s, outcome)` of
    /// equal outcome.
    pub runs: Vec<(String, Vec<OutcomeRun>)>,
}

/// One row of the report's failure-probability table: a configuration's
/// importance-sampling estimate at one `P_A` and the vulnerability scan's
/// single-outage estimate beside it.
#[derive(Debug, Clone)]
pub struct RareRow {
    /// The configuration (e.g. `remote-pilot`).
    pub label: String,
    /// The estimate.
    pub result: mission_sweep::rare::RareEventResult,
    /// The scan's estimate at the same link rates.
    pub scan_estimate: Option<f64>,
}

/// The report's answer to "what is the failure probability at the
/// availability my link is specified for": the table of estimates and the
/// vulnerability figures.
#[derive(Debug, Clone)]
pub struct RareSection {
    /// One row per configuration and `P_A`.
    pub rows: Vec<RareRow>,
    /// The vulnerability figure of each configuration.
    pub figures: Vec<Figure>,
}

/// The failure-probability section.
fn rare_html(h: &mut String, out: &Path, r: &RareSection) {
    h.push_str(
        "<h2>Failure probability at high availability</h2><p>Importance sampling of the \
         link's outages (<code>rpas rare</code>; <code>docs/rare-events.md</code>): every \
         sampled link trace has an outage before the end of the no-outage flight, the outages \
         are tilted longer and more frequent by the cross-entropy method, and each flight is \
         weighted by its likelihood ratio. The scan column is the independent single-outage \
         estimate from the shortest fatal outage d*(t0) (figures below), trustworthy where \
         lambda_off H is small. k-hat above 0.7 or few failures: do not trust the \
         interval.</p><table><tr><th>configuration</th><th>P_A</th><th>p</th>\
         <th>95% interval</th><th>95% upper bound</th><th>CoV</th><th>flights (pilots)</th>\
         <th>failures</th><th>k-hat</th><th>speed-up</th><th>scan p</th></tr>",
    );
    let sci = |x: f64| format!("{x:.2e}");
    for row in &r.rows {
        let e = &row.result.estimate;
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>[{}, {}]</td><td>{}</td><td>{}</td>             <td>{} ({})</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            row.label,
            row.result.p_a,
            sci(e.estimate),
            sci(e.interval_95[0]),
            sci(e.interval_95[1]),
            e.upper_bound_95.map_or_else(|| "&ndash;".into(), sci),
            e.coefficient_of_variation
                .map_or_else(|| "&ndash;".into(), |c| format!("{:.1}%", 100.0 * c)),
            e.flights,
            row.result.pilot_flights,
            e.failures_observed,
            e.pareto_k
                .map_or_else(|| "&ndash;".into(), |k| format!("{k:.2}")),
            e.speedup
                .map_or_else(|| "&ndash;".into(), |x| format!("{x:.0}")),
            row.scan_estimate.map_or_else(|| "&ndash;".into(), sci),
        );
    }
    h.push_str("</table>");
    for row in &r.rows {
        for w in &row.result.estimate.warnings {
            let _ = write!(
                h,
                "<p class=\"warn\">{} at P_A = {}: {w}</p>",
                row.label, row.result.p_a
            );
        }
    }
    for f in &r.figures {
        figure_html(h, out, f, "");
    }
}

/// One configuration of a report: its label, envelopes and figures.
#[derive(Debug, Clone)]
pub struct Section {
    /// The configuration's name (e.g. `remote-pilot`).
    pub label: String,
    /// Its envelopes.
    pub report: EnvelopeReport,
    /// Its figures.
    pub figures: Vec<Figure>,
}

/// One figure of the index: its PNG (relative to `out`) and its caption
/// after `prefix`.
fn figure_html(h: &mut String, out: &Path, f: &Figure, prefix: &str) {
    let _ = write!(
        h,
        "<figure><img src=\"{}\"><figcaption>{prefix}{}</figcaption></figure>",
        rel(out, &f.png),
        f.caption
    );
}

/// The latency section: margins table, outcome runs, figure, paragraph.
fn latency_html(h: &mut String, out: &Path, l: &LatencySection) {
    h.push_str(
        "<h2>Why latency breaks the mission</h2><p>The inner loop's linear margins (the flown \
         gains; <code>rpas margins</code>): the one-way latency eps at which the linear closed \
         loop with the round-trip delay 2 eps becomes unstable.</p><table><tr><th>loop</th>\
         <th>eps margin, design point</th><th>eps margin, mission trim</th>\
         <th>crossover, mission trim (rad/s)</th></tr>",
    );
    let ms =
        |t: Option<f64>| t.map_or_else(|| "none".to_string(), |t| format!("{:.1} ms", 0.5e3 * t));
    for ((name, d), (_, m)) in l
        .margins
        .design_point
        .named()
        .into_iter()
        .zip(l.margins.mission_trim.named())
    {
        let _ = write!(
            h,
            "<tr><td>{name}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            ms(d.delay_margin_s),
            ms(m.delay_margin_s),
            m.crossover_rad_s
                .map_or_else(|| "-".to_string(), |w| format!("{w:.1}"))
        );
    }
    h.push_str("</table><table><tr><th>configuration</th><th>outcome by eps at P_A = 1</th></tr>");
    for (label, runs) in &l.runs {
        let text: Vec<String> = runs
            .iter()
            .map(|(lo, hi, c)| format!("{:.0}-{:.0} ms {c}", 1e3 * lo, 1e3 * hi))
            .collect();
        let _ = write!(
            h,
            "<tr><td>{label}</td><td style=\"text-align:left\">{}</td></tr>",
            text.join("; ")
        );
    }
    h.push_str("</table>");
    figure_html(h, out, &l.figure, "");
    let _ = write!(h, "<p>{}</p>", l.paragraph);
    for f in &l.flights {
        figure_html(h, out, f, "");
    }
}

/// `p` relative to `out` (as written in the page).
fn rel(out: &Path, p: &Path) -> String {
    p.strip_prefix(out)
        .unwrap_or(p)
        .to_string_lossy()
        .into_owned()
}

/// A fraction as a percentage with two decimals.
fn pct(x: f64) -> String {
    format!("{:.2}%", 100.0 * x)
}

/// What the report's page shows (figure paths relative to its folder).
#[derive(Debug, Clone, Copy)]
pub struct IndexPage<'a> {
    /// One section per autonomy split.
    pub sections: &'a [Section],
    /// The difference maps.
    pub diffs: &'a [Figure],
    /// The trajectories.
    pub trajectories: &'a [Figure],
    /// The latency section, if any.
    pub latency: Option<&'a LatencySection>,
    /// The failure probabilities at high availability, if any.
    pub rare: Option<&'a RareSection>,
    /// The report's time (s).
    pub total_s: f64,
}

/// The report's `index.html` in `out`: headline numbers, how to read the
/// figures, the maximum tolerable latency of every section, each section's
/// surface fit, grid cells and figures, the difference maps, the latency
/// section, the failure probabilities at high availability and the
/// trajectories.
#[must_use]
pub fn index_html(out: &Path, page: &IndexPage<'_>) -> String {
    let &IndexPage {
        sections,
        diffs,
        trajectories,
        latency,
        rare,
        total_s,
    } = page;
    let mut h = String::new();
    let test_double = sections.iter().any(|s| s.report.test_double);
    let mission = sections
        .first()
        .map(|s| s.report.mission.clone())
        .unwrap_or_default();
    let _ = write!(
        h,
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>rpas report: {mission}</title>\
         <style>body{{font-family:sans-serif;max-width:1200px;margin:auto}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:3px 8px;text-align:right}}\
         figure{{display:inline-block;width:48%;margin:0.5%}}img{{width:100%}}\
         .warn{{background:#fdd;border:2px solid #c00;padding:8px;font-weight:bold}}</style></head><body>\
         <h1>Mission success under C2 latency and loss: {mission}</h1>"
    );
    if test_double {
        h.push_str(
            "<p class=\"warn\">These figures come from the SYNTHETIC TEST DOUBLE runner \
             (<code>--runner synthetic</code>): invented outcomes that exercise the sweep, envelope and \
             figure code. They are NOT simulation results.</p>",
        );
    }
    h.push_str("<h2>Headline numbers</h2><table><tr><th>configuration</th><th>runs</th><th>success rate [Wilson 95%]</th><th>sweep time (s)</th><th>samples/s</th></tr>");
    for Section {
        label: split,
        report: r,
        ..
    } in sections
    {
        let _ = write!(
            h,
            "<tr><td>{split}</td><td>{}</td><td>{} [{}, {}]</td><td>{:.1}</td><td>{:.0}</td></tr>",
            r.runs,
            pct(r.success_rate),
            pct(r.success_rate_ci.0),
            pct(r.success_rate_ci.1),
            r.sweep_elapsed_s,
            r.sweep_samples_per_s
        );
    }
    let _ = write!(h, "</table><p>Total report time: {total_s:.1} s.</p>");
    if let Some(first) = sections.first() {
        tables::link_table(&mut h, &first.report);
        tables::how_to_read(&mut h, &first.report);
    }
    h.push_str(
        "<h2>Maximum tolerable latency eps (ms)</h2><p>Largest latency up to which the \
         success probability stays at or above the level, with a conservative and an \
         optimistic bound: from the fitted surface at availabilities near the top, where the \
         levels are reached (bounds from its 95% band), and from the bins of the availability \
         bands (bounds from the bins' Wilson intervals). &ldquo;+&rdquo;: reaches the top of \
         the swept range; &ldquo;&lt;&rdquo;: below the first latency; &ndash;: not reached \
         even optimistically.</p>",
    );
    for s in sections {
        limits_table::latency_tables(&mut h, &s.label, &s.report);
    }
    for Section {
        label: split,
        report: r,
        figures: figs,
    } in sections
    {
        let _ = write!(
            h,
            "<h2>{split}</h2><p>Maps: {}.</p>",
            tables::resolution_note(r)
        );
        tables::surface_summary(&mut h, r);
        tables::cells_table(&mut h, r);
        for f in figs {
            figure_html(&mut h, out, f, &format!("{split}: "));
        }
    }
    h.push_str("<h2>Difference maps</h2>");
    if diffs.is_empty() && sections.iter().any(|s| !s.report.cells.is_empty()) {
        h.push_str("<p>A grid design has no maps: its configurations are compared cell by cell in the tables above.</p>");
    }
    for f in diffs {
        figure_html(&mut h, out, f, "");
    }
    if let Some(l) = latency {
        latency_html(&mut h, out, l);
    }
    if let Some(r) = rare {
        rare_html(&mut h, out, r);
    }
    if !trajectories.is_empty() {
        h.push_str("<h2>Trajectories</h2>");
    }
    for f in trajectories {
        figure_html(&mut h, out, f, "");
    }
    h.push_str("</body></html>\n");
    h
}
