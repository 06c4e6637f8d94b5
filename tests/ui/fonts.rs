//! Every character the program's text uses is in the window's fonts: no
//! string drawn as "boid 1 ▯ boid 5" for an arrow the font lacks.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::collections::BTreeMap;
use std::path::Path;

/// Every non-ASCII character on a line of code (not a comment) under `dir`,
/// with the first place it is used.
fn characters_in_code(dir: &Path, found: &mut BTreeMap<char, String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            characters_in_code(&path, found);
            continue;
        }
        if path.extension().is_none_or(|ext| ext != "rs") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for (number, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("//") {
                continue;
            }
            for c in line.chars().filter(|c| !c.is_ascii()) {
                found.entry(c).or_insert_with(|| {
                    format!("{}:{}: {}", path.display(), number + 1, line.trim())
                });
            }
        }
    }
}

/// Bug: "leader: boid 1 → boid 5" was drawn "boid 1 ▯ boid 5": the window's
/// fonts had no arrow. Every character the code's text uses (messages,
/// labels, tooltips, the status line) must be in egui's fonts, in the
/// proportional and the monospace family.
#[test]
fn bug_a_character_of_the_ui_text_was_missing_from_the_font() {
    let ctx = egui::Context::default();
    flockfield::ui::install_fonts(&ctx);
    ctx.run_ui(egui::RawInput::default(), |_| {})
        .textures_delta
        .clear();
    let mut found = BTreeMap::new();
    characters_in_code(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut found,
    );
    assert!(
        found.contains_key(&'α'),
        "the scan found no Greek letter: it reads nothing"
    );
    let missing: Vec<String> = ctx.fonts_mut(|fonts| {
        found
            .iter()
            .filter(|(c, _)| {
                [
                    egui::FontId::proportional(14.0),
                    egui::FontId::monospace(14.0),
                ]
                .iter()
                .any(|font| !fonts.has_glyph(font, **c))
            })
            .map(|(c, place)| format!("{c:?} (U+{:04X}) at {place}", u32::from(*c)))
            .collect()
    });
    assert!(
        missing.is_empty(),
        "not in the window's fonts:\n{}",
        missing.join("\n")
    );
}
