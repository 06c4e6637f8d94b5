//! `flockfield report`, a run as a self-contained web page, checked
//! in a real browser (headless Chromium: skipped with a message when none is
//! installed, a failure when `CI` is set, since `.ci/run` installs it).
#![allow(clippy::unwrap_used)]

use crate::common;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::common::flockfield;

/// A headless Chromium, if one is installed (`FLOCKFIELD_BROWSER` overrides).
fn browser() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("FLOCKFIELD_BROWSER") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "google-chrome-stable",
    ]
    .iter()
    .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
    .find(|candidate| candidate.is_file())
}

fn browser_or_skip(test: &str) -> Option<PathBuf> {
    let found = browser();
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "{test}: no Chromium found; .ci/run installs Debian's `chromium`"
        );
        eprintln!("{test}: skipped, no browser installed (apt-get install chromium)");
    }
    found
}

/// Runs the browser on `url` with `args`, killed after two minutes.
fn run_browser(browser: &Path, profile: &Path, args: &[&str], url: &str) -> String {
    let mut child = std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
            "--allow-file-access-from-files",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::Builder::new()
        .name("browser-stdout".to_owned())
        .spawn(move || {
            let mut text = String::new();
            std::io::Read::read_to_string(&mut stdout, &mut text).unwrap();
            text
        })
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("the browser did not finish in 120 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    reader.join().unwrap()
}

fn make_report(dir: &Path, scenario: &str, extra: &[&str]) -> std::process::Output {
    flockfield()
        .args(["report", scenario, "--t-end", "60", "--width", "900"])
        .args(["--gif-frames", "20", "--gif-size", "320x180"])
        .args(extra)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap()
}

/// Every `attr="…"` value in `html`.
fn attributes(html: &str, attr: &str) -> Vec<String> {
    let key = format!("{attr}=\"");
    html.match_indices(&key)
        .map(|(at, _)| {
            let rest = &html[at + key.len()..];
            rest[..rest.find('"').unwrap()].to_owned()
        })
        .collect()
}

fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&nbsp;", " ")
        .replace("&amp;", "&")
}

/// The summary table's rows as (data-field, value cell), from the page's HTML.
fn table_rows(html: &str) -> Vec<(String, String)> {
    html.split("<tr data-field=\"")
        .skip(1)
        .map(|row| {
            let field = row[..row.find('"').unwrap()].to_owned();
            let cells: Vec<&str> = row.split("<td").skip(1).collect();
            let value = cells[1];
            let value = &value[value.find('>').unwrap() + 1..value.find("</td>").unwrap()];
            (field, unescape(value))
        })
        .collect()
}

/// Checks that every row shows the JSON summary's value (7 significant digits).
fn assert_rows_show_the_summary(rows: &[(String, String)], json: &serde_json::Value) {
    let mut numbers = 0;
    for (field, shown) in rows {
        let value = field.split('.').fold(json, |value, key| &value[key]);
        match value {
            serde_json::Value::Number(number) => {
                let expected = number.as_f64().unwrap();
                let text = shown.trim_end_matches(" s").replace("boid ", "");
                let parsed: f64 = text
                    .parse()
                    .unwrap_or_else(|_| panic!("{field}: `{shown}` is not a number"));
                assert!(
                    (parsed - expected).abs() <= 5e-7 * expected.abs() + 1e-300,
                    "{field}: the page shows {shown}, the summary has {expected}"
                );
                numbers += 1;
            }
            serde_json::Value::Null if field == "error" => assert_eq!(shown, "no"),
            serde_json::Value::Null => assert_eq!(shown, "—", "{field}"),
            serde_json::Value::String(text) => assert_eq!(shown, text, "{field}"),
            serde_json::Value::Object(steps) if field == "steps" => {
                let expected: Vec<String> = [
                    "rejected_error",
                    "rejected_domain",
                    "rejected_singular",
                    "rejected_rise",
                ]
                .iter()
                .map(|key| steps[*key].to_string())
                .collect();
                assert_eq!(shown, &expected.join(", "), "{field}");
            }
            serde_json::Value::Array(errors) if field == "final_heading_error" => {
                // The row shows the largest in size, in radians.
                let expected = errors
                    .iter()
                    .map(|error| error.as_f64().unwrap())
                    .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                    .unwrap();
                let parsed: f64 = shown.trim_end_matches(" rad").parse().unwrap();
                assert!(
                    (parsed - expected).abs() <= 5e-7 * expected.abs(),
                    "{field}: the page shows {shown}, the largest error is {expected}"
                );
            }
            other => panic!("{field}: unexpected {other}"),
        }
    }
    assert!(numbers >= 15, "only {numbers} numbers in the table");
}

fn gpu_expected() -> bool {
    std::env::var_os("CI").is_some() || common::gpu().is_some()
}

#[test]
fn the_report_is_self_contained_and_shows_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let output = make_report(&out, "arrowhead", &[]);
    common::assert_success(&output);
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(!html.contains("<script"), "no scripts");
    let links: Vec<String> = attributes(&html, "src")
        .into_iter()
        .chain(attributes(&html, "href"))
        .collect();
    assert!(links.len() >= 8, "{links:?}");
    for link in &links {
        assert!(
            !link.contains("://") && !link.starts_with("//"),
            "{link}: nothing from the network"
        );
        assert!(out.join(link).is_file(), "{link} is in the folder");
    }
    let images = attributes(&html, "src");
    assert!(images.contains(&"trajectories.png".to_owned()));
    assert!(images.contains(&"signals.png".to_owned()));
    if gpu_expected() {
        assert!(images.contains(&"run.gif".to_owned()), "{html}");
        let gif = std::fs::read(out.join("run.gif")).unwrap();
        assert!(gif.starts_with(b"GIF89a"));
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_rows_show_the_summary(&table_rows(&html), &json);
    assert!(
        html.contains("t = 12.40711 s: the flock split around the obstacles"),
        "what happened when"
    );
    assert!(html.contains("<pre id=\"scenario\">"), "the parameters");
    let toml = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert!(flockfield::config::parse(&toml, Path::new("scenario.toml")).is_ok());
}

#[test]
fn the_report_opens_in_a_real_browser() {
    let Some(browser) = browser_or_skip("the_report_opens_in_a_real_browser") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    common::assert_success(&make_report(&out, "arrowhead", &[]));
    // The check runs in a copy of the page: the report itself has no script.
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    let check = r#"<script>
window.addEventListener('load', () => {
  const images = [...document.images].map(i => ({src: i.getAttribute('src'), width: i.naturalWidth, complete: i.complete}));
  const rows = [...document.querySelectorAll('#summary tr[data-field]')].map(r => [r.dataset.field, r.cells[1].textContent]);
  const pre = document.createElement('pre');
  pre.id = 'check-result';
  pre.textContent = JSON.stringify({images, rows});
  document.body.appendChild(pre);
});
</script>
</body>"#;
    std::fs::write(out.join("check.html"), html.replace("</body>", check)).unwrap();
    let profile = dir.path().join("profile");
    let dom = run_browser(
        &browser,
        &profile,
        &["--dump-dom"],
        &format!("file://{}", out.join("check.html").display()),
    );
    let start = dom.find("<pre id=\"check-result\">").unwrap_or_else(|| {
        panic!(
            "the load handler never ran:\n{}",
            &dom[..dom.len().min(2000)]
        )
    });
    let rest = &dom[start + "<pre id=\"check-result\">".len()..];
    let result: serde_json::Value =
        serde_json::from_str(&unescape(&rest[..rest.find("</pre>").unwrap()])).unwrap();
    let images = result["images"].as_array().unwrap();
    let expected = if gpu_expected() { 3 } else { 2 };
    assert_eq!(images.len(), expected, "{images:?}");
    for image in images {
        assert!(
            image["width"].as_u64().unwrap() > 0 && image["complete"].as_bool().unwrap(),
            "{image} did not decode"
        );
    }
    let rows: Vec<(String, String)> = result["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| {
            (
                row[0].as_str().unwrap().to_owned(),
                row[1].as_str().unwrap().to_owned(),
            )
        })
        .collect();
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_rows_show_the_summary(&rows, &json);

    // A screenshot, kept beside the test binaries (the README's comes from here).
    let screenshot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report_in_chromium.png");
    std::fs::remove_file(&screenshot).ok();
    run_browser(
        &browser,
        &profile,
        &[
            &format!("--screenshot={}", screenshot.display()),
            "--window-size=1280,2400",
        ],
        &format!("file://{}", out.join("index.html").display()),
    );
    let (width, height, pixels) = common::read_png(&screenshot);
    assert_eq!((width, height), (1280, 2400));
    let distinct: std::collections::HashSet<&[u8]> = pixels.chunks_exact(4).collect();
    assert!(
        distinct.len() > 100,
        "the page drew: {} colours",
        distinct.len()
    );
    eprintln!("screenshot: {}", screenshot.display());
}

#[test]
fn a_run_that_stops_is_reported_up_to_the_stop() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("doomed.toml");
    std::fs::write(&scenario, common::DOOMED_SCENARIO).unwrap();
    let out = dir.path().join("report");
    let output = make_report(&out, scenario.to_str().unwrap(), &[]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the report shows the run up to then"),
        "{stderr}"
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        html.contains("<p class=\"stop\" id=\"stop\">The run stopped at t = 0.646 s"),
        "{html}"
    );
    assert!(
        html.contains(": the run stopped: moving obstacle 1 (speed 12.000) runs into the flock")
            && html.contains("; at t = 0.645943 s no step"),
        "what happened when"
    );
    for file in [
        "trajectories.png",
        "signals.png",
        "summary.json",
        "summary.md",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
}

#[test]
fn bad_report_options_are_refused_before_any_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    for (args, message) in [
        (
            vec!["--gif-frames", "0"],
            "--gif-frames is 0; give 1 to 2000",
        ),
        (vec!["--t-end", "nan"], "--t-end is NaN"),
        (vec!["--width", "100000"], "--width is 100000"),
    ] {
        let output = flockfield()
            .args(["report", "arrowhead"])
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{args:?}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
    assert!(!out.exists());
}

/// The panel's "web report" row: the same report, of the values in force,
/// on a thread of its own that the window polls.
#[test]
fn the_windows_report_job_writes_the_page() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("from-window");
    let mut scenario = common::builtin("arrowhead").scenario;
    // A value tuned in the panel shows in the page's parameters.
    scenario.params.gains.delta1 = flockfield::sim::params::PerBoid::All(3.5);
    let job = flockfield::app::job::report(&scenario, &out).unwrap();
    assert_eq!(job.what(), format!("the report in {}", out.display()));
    let message = job.wait().unwrap();
    assert!(
        message.starts_with(&format!("wrote {}", out.join("index.html").display())),
        "{message}"
    );
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(html.contains("arrowhead (from the window)"), "the source");
    let toml = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    assert!(toml.contains("delta1 = 3.5"), "{toml}");
    // Values outside the domain are refused before any thread or file.
    scenario.params.gains.delta1 = flockfield::sim::params::PerBoid::All(-1.0);
    let error = flockfield::app::job::report(&scenario, &dir.path().join("never")).unwrap_err();
    assert!(error.contains("cannot report on these values"), "{error}");
    assert!(!dir.path().join("never").exists());
}
