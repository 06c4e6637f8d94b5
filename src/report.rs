//! `flockfield report`: one run as a self-contained web page.
//!
//! How it works: the run is recorded and drawn as by `figures` (PNG and SVG),
//! the summary goes beside it as JSON and Markdown, the scenario as TOML, and
//! an animated GIF of the run comes from the headless renderer (the window's
//! look). `index.html` refers to those files by relative names only: no
//! script, no font or style sheet from the network, so the folder opens
//! offline and a CI job can publish it as an artifact. Everything is made in
//! memory first and written file by file (each atomically), `index.html`
//! last: a failed report leaves no page pointing at missing files.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::figures::{self, DrawnFile, FiguresError, FiguresOptions, Format, SampledRun};
use crate::headless::{self, RenderOptions};
use crate::scene::ViewSettings;
use crate::sim::ValidScenario;

/// Options of `flockfield report`.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportOptions {
    /// Simulated duration (s, default: 300).
    pub t_end_secs: f64,
    /// Width of the figures in pixels (default: 1500).
    pub width: u32,
    /// Size of the GIF in pixels (default: 480×270).
    pub gif_size: [u32; 2],
    /// Frames of the GIF (default: 100, spread over the run).
    pub gif_frames: u32,
    /// Make a GIF (default: on; needs a GPU adapter, lavapipe will do).
    pub gif: bool,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            t_end_secs: 300.0,
            width: 1500,
            gif_size: [480, 270],
            gif_frames: 100,
            gif: true,
        }
    }
}

/// The most GIF frames a report makes.
pub const MAX_GIF_FRAMES: u32 = 2000;
/// How long the report's GIF plays (s).
const GIF_PLAY_SECS: f64 = 20.0;

/// What a report made.
#[derive(Clone, Debug)]
pub struct ReportOutcome {
    /// The run.
    pub recording: SampledRun,
    /// `DIR/index.html`.
    pub page: PathBuf,
    /// Every file written, the page last.
    pub files: Vec<PathBuf>,
    /// Why there is no GIF, if there is none.
    pub no_animation: Option<String>,
}

/// Escapes text for HTML.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Makes the report of `scenario` (shown as `source`) in `dir`.
pub fn run(
    scenario: &ValidScenario,
    source: &str,
    options: &ReportOptions,
    dir: &Path,
) -> Result<ReportOutcome, FiguresError> {
    let figure_options = FiguresOptions {
        t_end_secs: options.t_end_secs,
        width: options.width,
        ..FiguresOptions::default()
    };
    figures::check_options(&figure_options)?;
    if options.gif && !(1..=MAX_GIF_FRAMES).contains(&options.gif_frames) {
        return Err(FiguresError::Options(format!(
            "--gif-frames is {}; give 1 to {MAX_GIF_FRAMES}",
            options.gif_frames
        )));
    }
    figures::prepare_dir(dir)?;
    let (recording, comparison) = figures::record_both_parkings(scenario, &figure_options)?;
    let (panels, mut files) = figures::draw_all(
        &recording,
        comparison.as_ref(),
        &figure_options,
        &[Format::Png, Format::Svg],
    )?;
    files.push(DrawnFile {
        name: "summary.json".to_owned(),
        bytes: serde_json::to_string_pretty(&recording.summary)
            .map_err(|error| FiguresError::Draw(format!("summary to JSON: {error}")))?
            .into_bytes(),
    });
    let toml = crate::config::to_toml(&scenario.scenario)?;
    files.push(DrawnFile {
        name: "scenario.toml".to_owned(),
        bytes: toml.clone().into_bytes(),
    });
    let mut written = figures::write_files(dir, &files)?;

    let no_animation = if options.gif {
        let path = dir.join("run.gif");
        match animate(scenario, &recording, options, &path) {
            Ok(()) => {
                written.push(path);
                None
            }
            Err(why) => Some(why),
        }
    } else {
        Some("left out (--gif off)".to_owned())
    };
    let html = page(
        &recording,
        source,
        &panels,
        &toml,
        no_animation.as_deref(),
        &files,
    );
    let page_path = dir.join("index.html");
    written.extend(figures::write_files(
        dir,
        &[DrawnFile {
            name: "index.html".to_owned(),
            bytes: html.into_bytes(),
        }],
    )?);
    Ok(ReportOutcome {
        recording,
        page: page_path,
        files: written,
        no_animation,
    })
}

/// The GIF: `gif_frames` frames over the run (up to the last sample before a
/// stop), playing in [`GIF_PLAY_SECS`].
fn animate(
    scenario: &ValidScenario,
    recording: &SampledRun,
    options: &ReportOptions,
    path: &Path,
) -> Result<(), String> {
    let samples = &recording.samples;
    let end = if recording.stop().is_some() {
        samples
            .len()
            .checked_sub(2)
            .and_then(|k| samples.get(k))
            .map_or(0.0, |sample| sample.t)
    } else {
        recording.end_secs()
    };
    let mut end = end;
    // The render is a second run on its own frame grid, and the grid clips
    // the integrator's steps: a run that stops may stop a little earlier
    // there. Then the GIF ends a frame before that stop.
    for _attempt in 0..2 {
        if end <= 0.0 {
            return Err("the run stopped before its first sample".to_owned());
        }
        let fps = f64::from(options.gif_frames) / end;
        let render = RenderOptions {
            out_dir: None,
            gif: Some(path.to_owned()),
            t_end_secs: end,
            fps,
            size: options.gif_size,
            view: ViewSettings {
                labels: true,
                ..RenderOptions::default().view
            },
            gif_speed: (end / GIF_PLAY_SECS).max(1.0),
            ..RenderOptions::default()
        };
        match headless::run(scenario, &render, |_, _| {}) {
            Ok(_) => return Ok(()),
            Err(headless::HeadlessError::Simulation { time_secs, .. }) if time_secs < end => {
                end = time_secs - end / f64::from(options.gif_frames);
            }
            Err(error) => return Err(error.to_string()),
        }
    }
    Err(format!(
        "the render's run stopped before t = {end:.3} s twice"
    ))
}

fn moments_list(recording: &SampledRun) -> Vec<(f64, String)> {
    let moments = recording.moments();
    let mut list: Vec<(f64, String)> = [
        (moments.formed_at, "the formation formed (error below 1)"),
        (moments.split_at, "the flock split around the obstacles"),
        (moments.passed_at, "the last boid passed the obstacles"),
        (moments.rejoined_at, "the formation rejoined"),
        (moments.arrived_at, "the leader arrived at its target"),
        (
            recording.summary.converged_at,
            "the flock converged (at rest, in formation)",
        ),
    ]
    .into_iter()
    .filter_map(|(t, what)| Some((t?, what.to_owned())))
    .collect();
    for event in &recording.summary.events {
        list.push((
            event.time_secs,
            format!(
                "event: {} (L {} → {})",
                event.text,
                figures::summary_md::number(event.lyapunov_before),
                figures::summary_md::number(event.lyapunov_after)
            ),
        ));
    }
    if let Some(why) = recording.stop() {
        list.push((recording.end_secs(), format!("the run stopped: {why}")));
    }
    list.sort_by(|a, b| a.0.total_cmp(&b.0));
    list
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;max-width:1560px;margin:2em auto;padding:0 1em;color:#1e1e22;line-height:1.45}\
h1{margin-bottom:.2em}.lede{color:#555;margin-top:0}\
table{border-collapse:collapse;margin:.5em 0 1.5em}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:left}\
td.number{text-align:right;font-variant-numeric:tabular-nums}th{background:#f2f2f5}\
img{max-width:100%;height:auto;border:1px solid #ddd}figure{margin:1em 0}figcaption{color:#555;font-size:.92em}\
pre{background:#f6f6f8;padding:1em;overflow:auto;font-size:.85em}.stop{color:#b01414;font-weight:600}\
.columns{display:flex;flex-wrap:wrap;gap:0 3em;align-items:flex-start}";

fn page(
    recording: &SampledRun,
    source: &str,
    panels: &[(usize, String)],
    toml: &str,
    no_animation: Option<&str>,
    files: &[DrawnFile],
) -> String {
    let summary = &recording.summary;
    let name = escape(&recording.name);
    let mut html = String::new();
    write!(
        html,
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>flockfield report: {name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>{name}</h1>\n<p class=\"lede\">flockfield {} report of <code>{}</code>: {} attraction, {} \
         integration, simulated to {} s.</p>\n",
        env!("CARGO_PKG_VERSION"),
        escape(source),
        escape(&summary.attraction),
        escape(&summary.method),
        figures::summary_md::number(summary.t_end),
    ).ok();
    if let Some(note) = figures::stop_note(recording) {
        writeln!(html, "<p class=\"stop\" id=\"stop\">{}</p>", escape(&note)).ok();
    }
    what_happened(&mut html, recording);
    summary_tables(&mut html, summary);
    let times: Vec<String> = panels.iter().map(|(_, caption)| escape(caption)).collect();
    write!(
        html,
        "<h2>Trajectories</h2>\n<figure>\n<img src=\"trajectories.png\" alt=\"{name}: the flock at {} times, paths so far, robots to scale\">\n\
         <figcaption>The analogue of the paper's Figs. 4 and 6: {}. Vector version: \
         <a href=\"trajectories.svg\">trajectories.svg</a>.</figcaption>\n</figure>\n\
         <h2>Signals</h2>\n<figure>\n<img src=\"signals.png\" alt=\"{name}: headings, controls, velocities, L, formation error and clearances over time\">\n\
         <figcaption>The analogue of Figs. 5 and 7; dotted lines mark the moments above. Vector version: \
         <a href=\"signals.svg\">signals.svg</a>.</figcaption>\n</figure>\n<h2>The run</h2>\n",
        panels.len(),
        times.join("; "),
    ).ok();
    match no_animation {
        None => {
            writeln!(
                html,
                "<figure>\n<img src=\"run.gif\" alt=\"{name}: the run, animated\">\n\
                 <figcaption>The run in {GIF_PLAY_SECS} s, as the window draws it (the leader's potential field).</figcaption>\n</figure>"
            ).ok();
        }
        Some(why) => {
            writeln!(
                html,
                "<p id=\"no-animation\">No animation: {}</p>",
                escape(why)
            )
            .ok();
        }
    }
    write!(
        html,
        "<h2>Parameters</h2>\n<pre id=\"scenario\">{}</pre>\n<h2>Files</h2>\n<ul>\n",
        escape(toml)
    )
    .ok();
    for file in files {
        writeln!(html, "<li><a href=\"{0}\">{0}</a></li>", escape(&file.name)).ok();
    }
    if no_animation.is_none() {
        html.push_str("<li><a href=\"run.gif\">run.gif</a></li>\n");
    }
    html.push_str("</ul>\n</body>\n</html>\n");
    html
}

/// "What happened": the moments, the events and a stop, in time order.
fn what_happened(html: &mut String, recording: &SampledRun) {
    html.push_str("<h2>What happened</h2>\n<ul id=\"happened\">\n");
    let list = moments_list(recording);
    if list.is_empty() {
        html.push_str("<li>nothing notable: no formation, split, arrival or event</li>\n");
    }
    for (t, what) in list {
        writeln!(
            html,
            "<li>t = {} s: {}</li>",
            figures::summary_md::number(t),
            escape(&what)
        )
        .ok();
    }
    html.push_str("</ul>\n");
}

/// The summary table (each row carries its JSON field) beside the passages.
fn summary_tables(html: &mut String, summary: &crate::simulate::Summary) {
    html.push_str("<div class=\"columns\">\n<div>\n<h2>Summary</h2>\n<table id=\"summary\">\n<tr><th>quantity</th><th>value</th></tr>\n");
    for (quantity, value, field) in figures::summary_md::rows(summary) {
        let class = if value.starts_with(|c: char| c.is_ascii_digit() || c == '-') {
            " class=\"number\""
        } else {
            ""
        };
        writeln!(
            html,
            "<tr data-field=\"{field}\"><td>{}</td><td{class}>{}</td></tr>",
            escape(&quantity),
            escape(&value)
        )
        .ok();
    }
    html.push_str("</table>\n</div>\n");
    if !summary.passages.is_empty() {
        html.push_str("<div>\n<h2>Passages</h2>\n<table id=\"passages\">\n<tr><th>boid</th><th>side</th><th>at (s)</th><th>y</th></tr>\n");
        for passage in &summary.passages {
            writeln!(
                html,
                "<tr><td>{}</td><td>{}</td><td class=\"number\">{}</td><td class=\"number\">{}</td></tr>",
                passage.boid,
                figures::summary_md::side(passage.side),
                figures::summary_md::optional(passage.time_secs, ""),
                figures::summary_md::optional(passage.lateral, "")
            ).ok();
        }
        html.push_str("</table>\n</div>\n");
    }
    html.push_str("</div>\n");
}
