//! The tables and paragraphs of the report's page that read one
//! configuration's envelopes: how to read the figures, the surface fit and
//! the cells of a grid design.

use std::fmt::Write as _;

use mission_analysis::envelope::EnvelopeReport;

/// A fraction as a whole percentage.
pub(super) fn pct0(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

/// A latency (s) in whole milliseconds.
pub(super) fn ms(x: f64) -> String {
    format!("{:.0}", 1e3 * x)
}

/// The link the sweep flew, when it is not the paper's: its family and
/// spec, and a replayed log's measured availability, continuity over
/// `tau_msg` and outage statistics (the figure of its outage lengths is
/// among the configuration's figures).
pub(super) fn link_table(h: &mut String, r: &EnvelopeReport) {
    let Some(l) = &r.link else {
        return;
    };
    let source = l.file.as_deref().map_or(
        "the mission file's <code>[link]</code> table".to_string(),
        |f| format!("<code>{}</code>", escape(f)),
    );
    let _ = write!(
        h,
        "<h2>The link flown</h2><p>Not the paper's Markov link: a <b>{}</b> link from {source} \
         (<code>docs/links.md</code>), spec <code>{}</code>. The importance sampler of the \
         failure-probability section tilts only the paper's link, so this report has none.",
        escape(&l.family),
        escape(&l.spec.to_string())
    );
    let Some(m) = &l.measured else {
        h.push_str(" The availability axis P_A is the family's, as the docs state.</p>");
        return;
    };
    let _ = write!(
        h,
        " A replay of measured logs: the P_A axis is not used, the measured record is flown \
         (its RCP metrics from <code>rcp_metrics::MeasuredMetrics</code>, the logs \
         pooled).</p><table><tr><th>logs</th><th>recorded (s)</th><th>P_A flown (mean of the \
         logs)</th><th>P_A pooled</th><th>P_C(tau_msg = {:.4} s)</th><th>outages</th>\
         <th>mean (s)</th><th>median (s)</th><th>95% (s)</th><th>longest (s)</th>\
         <th>mean on (s)</th></tr><tr><td>{}</td><td>{:.1}</td><td>{:.6}</td><td>{:.6}</td>\
         <td>{:.6}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td>\
         <td>{:.3}</td></tr></table>",
        m.tau_msg_s,
        m.logs,
        m.duration_s,
        m.availability,
        m.pooled_availability,
        m.continuity,
        m.outages,
        m.mean_outage_s,
        m.median_outage_s,
        m.p95_outage_s,
        m.max_outage_s,
        m.mean_on_s
    );
    for (k, l) in m.packet_latency.iter().enumerate() {
        let _ = write!(
            h,
            "<p>Packet log {}: {} of {} packets received, one-way latency mean {:.1} ms, \
             median {:.1} ms, 95% {:.1} ms, largest {:.1} ms (the sweep's latency axis eps is \
             the latency flown).</p>",
            k + 1,
            l.received,
            l.sent,
            1e3 * l.mean_s,
            1e3 * l.median_s,
            1e3 * l.p95_s,
            1e3 * l.max_s
        );
    }
}

/// `s` with the HTML special characters escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// How to read the figures: the resolution rule, the crossed-out bins, the
/// bands and the fitted surface, with `r`'s numbers.
pub(super) fn how_to_read(h: &mut String, r: &EnvelopeReport) {
    let min = r.settings.min_bin_count;
    let _ = write!(
        h,
        "<h2>How to read this report</h2><p>Every rate is shown with its uncertainty. \
         A rate of <i>k</i> successes in <i>n</i> runs carries its Wilson 95% interval \
         (bounds in the tables, bands on the line plots). A success map at <i>m</i> x <i>m</i> \
         bins is drawn only when each bin expects at least {min} runs (<i>N</i> / <i>m</i>&sup2; \
         &ge; {min}; the coarsest requested map is always drawn): with {min} runs the Wilson \
         interval of a 50% rate is about &plusmn;20 points and of a 90% rate about &plusmn;13, \
         so a finer map at the same <i>N</i> shows noise rather than structure (at \
         <i>N</i> = {} runs: {}). Bins with fewer than {min} runs are crossed out, and a \
         companion map gives the width of every bin's interval. The fitted success surface \
         uses every run at its own (P_A, eps) instead of bins: a logistic regression on a \
         tensor-product cubic B-spline basis with a roughness penalty chosen by AIC \
         (<code>mission_analysis::surface</code>), drawn with its contours and its pointwise 95% \
         band (delta method on the penalized Hessian), so that a few thousand runs give \
         readable contours. A grid design is analysed per cell.</p>",
        r.runs,
        resolution_note(r)
    );
}

/// Which resolutions were drawn and which left out, with their expected
/// runs per bin.
pub(super) fn resolution_note(r: &EnvelopeReport) -> String {
    if !r.cells.is_empty() {
        return format!(
            "a grid design of {} cells, analysed per cell",
            r.cells.len()
        );
    }
    #[allow(clippy::cast_precision_loss, reason = "counts below 2^53")]
    let per_bin = |n: usize| r.runs as f64 / (n * n).max(1) as f64;
    let drawn: Vec<String> = r
        .histograms
        .iter()
        .map(|h| format!("{0}x{0} ({1:.0} runs per bin)", h.n_eps, per_bin(h.n_eps)))
        .collect();
    let skipped: Vec<String> = r
        .resolutions_skipped
        .iter()
        .map(|s| format!("{0}x{0} ({1:.1})", s.bins, s.expected_per_bin))
        .collect();
    let mut text = format!("drawn {}", drawn.join(", "));
    if !skipped.is_empty() {
        let _ = write!(text, "; not drawn {}", skipped.join(", "));
    }
    text
}

/// The surface fit's numbers, or why there is none.
pub(super) fn surface_summary(h: &mut String, r: &EnvelopeReport) {
    let Some(s) = &r.surface else {
        if let Some(e) = &r.surface_error {
            let _ = write!(h, "<p>No fitted surface: {e}.</p>");
        }
        return;
    };
    let _ = write!(
        h,
        "<p>Fitted surface: {} runs at {} distinct (P_A, eps), {}x{} B-splines (degrees {}, {}), \
         smoothing lambda_A = {:e}, lambda_eps = {:e} (least AIC of {} candidates), effective \
         degrees of freedom {:.1}, deviance {:.1}, AIC {:.1}.",
        s.runs,
        s.points,
        s.basis.0,
        s.basis.1,
        s.degree.0,
        s.degree.1,
        s.lambda_pa,
        s.lambda_eps,
        s.candidates.len(),
        s.edf,
        s.deviance,
        s.aic
    );
    if let Some(c) = &r.calibration {
        let _ = write!(
            h,
            " Against the {}x{} bins: the surface's mean over a bin's runs lies inside the bin's \
             Wilson 95% interval in {} of {} bins ({}).",
            c.n_eps,
            c.n_pa,
            c.inside,
            c.bins,
            if c.bins > 0 {
                #[allow(clippy::cast_precision_loss, reason = "bin counts")]
                let f = c.inside as f64 / c.bins as f64;
                pct0(f)
            } else {
                "-".into()
            }
        );
    }
    h.push_str("</p>");
}

/// The cells of a grid design as a table.
pub(super) fn cells_table(h: &mut String, r: &EnvelopeReport) {
    if r.cells.is_empty() {
        return;
    }
    h.push_str(
        "<table><tr><th>P_A</th><th>eps (ms)</th><th>runs</th><th>success [Wilson 95%]</th>\
         <th>completion time (s), mean &plusmn; sd</th></tr>",
    );
    for c in &r.cells {
        let rate = match (c.success_rate, c.wilson_lo, c.wilson_hi) {
            (Some(p), Some(lo), Some(hi)) => {
                format!("{:.1}% [{:.1}, {:.1}]", 100.0 * p, 100.0 * lo, 100.0 * hi)
            }
            _ => "&ndash;".into(),
        };
        let time = match (c.time_mean_s, c.time_std_s) {
            (Some(m), Some(sd)) => format!("{m:.1} &plusmn; {sd:.1}"),
            (Some(m), None) => format!("{m:.1}"),
            _ => "&ndash;".into(),
        };
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{rate}</td><td>{time}</td></tr>",
            c.p_a,
            ms(c.eps_s),
            c.count
        );
    }
    h.push_str("</table>");
}
