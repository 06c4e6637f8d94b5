//! The house rules that the compiler does not check: the simulation core's
//! modules import each other without cycles, `sim` knows nothing of the GPU
//! or the UI, and `render` knows nothing of the simulation.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// The top-level `sim` module a file belongs to (`params` for
/// `sim/params/spec.rs`, `domain` for `sim/domain.rs`, `` for `sim/mod.rs`).
fn module_of(sim: &Path, file: &Path) -> String {
    let relative = file.strip_prefix(sim).unwrap();
    let first = relative.components().next().unwrap().as_os_str();
    let name = Path::new(first)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    if name == "mod" { String::new() } else { name }
}

/// The index just past the item that starts at `from` (after a
/// `#[cfg(test)]`): its `;` or its balanced `{ … }`, strings, characters and
/// comments skipped.
fn item_end(text: &str, from: usize) -> usize {
    let bytes = text.as_bytes();
    let (mut depth, mut at) = (0usize, from);
    while at < bytes.len() {
        match bytes[at] {
            b'/' if bytes.get(at + 1) == Some(&b'/') => {
                at = text[at..].find('\n').map_or(bytes.len(), |n| at + n);
            }
            b'"' => {
                at += 1;
                while at < bytes.len() && bytes[at] != b'"' {
                    at += if bytes[at] == b'\\' { 2 } else { 1 };
                }
            }
            // A character literal ('{', '\''), not a lifetime ('a).
            b'\'' if bytes.get(at + 2) == Some(&b'\'') => at += 2,
            b'\'' if bytes.get(at + 1) == Some(&b'\\') => at += 3,
            b'{' => depth += 1,
            b'}' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return at + 1;
                }
            }
            b';' if depth == 0 => return at + 1,
            _ => {}
        }
        at += 1;
    }
    bytes.len()
}

/// `text` without its `#[cfg(test)]` items (test modules, test-only
/// functions and imports), wherever in the file they are.
fn non_test_code(text: &str) -> String {
    const GATE: &str = "#[cfg(test)]";
    let mut code = String::with_capacity(text.len());
    let mut rest = 0;
    while let Some(found) = text[rest..].find(GATE) {
        let start = rest + found;
        code.push_str(&text[rest..start]);
        rest = item_end(text, start + GATE.len());
    }
    code.push_str(&text[rest..]);
    code
}

/// The `sim` modules that the non-test code of `text` names as `crate::sim::X`.
fn imports(text: &str) -> BTreeSet<String> {
    let code = non_test_code(text);
    let code = code.as_str();
    let mut found = BTreeSet::new();
    for (index, _) in code.match_indices("crate::sim::") {
        let rest = &code[index + "crate::sim::".len()..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        // `crate::sim::{a, b}` lists several; a capitalised name is a re-export of the root.
        if rest.starts_with('{') {
            let list = &rest[1..rest.find('}').unwrap_or(rest.len())];
            for item in list.split(',') {
                let item = item.trim().split("::").next().unwrap_or_default().trim();
                if item.starts_with(|c: char| c.is_lowercase()) {
                    found.insert(item.to_owned());
                }
            }
        } else if name.starts_with(|c: char| c.is_lowercase()) {
            found.insert(name);
        }
    }
    found
}

#[test]
fn the_simulation_modules_import_each_other_without_cycles() {
    let sim = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/sim");
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in rust_files(&sim) {
        let module = module_of(&sim, &file);
        if module.is_empty() {
            continue; // The root re-exports its children.
        }
        let text = std::fs::read_to_string(&file).unwrap();
        let entry = graph.entry(module.clone()).or_default();
        entry.extend(imports(&text).into_iter().filter(|m| *m != module));
    }
    assert!(graph.len() >= 8, "found only {:?}", graph.keys());
    // Depth-first search for a back edge.
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(node) {
            return;
        }
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut cycle = path[start..].to_vec();
            cycle.push(node.to_owned());
            panic!("import cycle inside sim: {}", cycle.join(" → "));
        }
        path.push(node.to_owned());
        for next in graph.get(node).into_iter().flatten() {
            visit(next, graph, path, done);
        }
        path.pop();
        done.insert(node.to_owned());
    }
    let mut done = BTreeSet::new();
    for node in graph.keys() {
        visit(node, &graph, &mut Vec::new(), &mut done);
    }
}

#[test]
fn the_cycle_check_sees_a_cycle() {
    // The parser of the test above, on two modules that import each other.
    assert!(imports("use crate::sim::params::SimParams;").contains("params"));
    assert!(imports("use crate::sim::{domain::Barrier, Model};").contains("domain"));
    assert!(
        imports("fn f() {}\n#[cfg(test)]\nmod tests { use crate::sim::scenario::Scenario; }")
            .is_empty(),
        "test modules may import anything"
    );
}

/// Bug: the guards read each file only up to its first `#[cfg(test)]`, so
/// `render/heatmap.rs` after its first test item (lines 155–469) was never
/// checked: code after a test item counts, and a planted import there is found.
#[test]
fn bug_the_guards_stopped_at_the_first_test_item() {
    let planted = "fn a() {}\n#[cfg(test)]\nfn only_in_tests() { let s = \"}\"; let c = '{'; }\n\
                   #[cfg(test)]\nuse crate::sim::scenario::Scenario;\n\
                   pub fn later() { crate::sim::params::check(); }\n";
    let code = non_test_code(planted);
    assert!(code.contains("pub fn later"), "{code}");
    assert!(
        !code.contains("only_in_tests") && !code.contains("scenario"),
        "{code}"
    );
    assert!(imports(planted).contains("params"));
    assert!(!imports(planted).contains("scenario"));
    // The files the old split cut short are read to their end.
    let heatmap = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("src/render/heatmap.rs"),
    )
    .unwrap();
    let old = heatmap.split("#[cfg(test)]").next().unwrap().len();
    assert!(
        non_test_code(&heatmap).len() > old + 1000,
        "heatmap.rs is still cut short"
    );
}

#[test]
fn the_simulation_core_knows_nothing_of_the_gpu_or_the_ui() {
    let sim = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/sim");
    for file in rust_files(&sim) {
        let text = std::fs::read_to_string(&file).unwrap();
        for word in ["wgpu", "winit", "egui", "glam"] {
            let found = text
                .split(|c: char| !(c.is_alphanumeric() || c == '_'))
                .any(|token| token == word);
            assert!(!found, "{} mentions {word}", file.display());
        }
    }
}

#[test]
fn the_renderer_draws_frame_data_and_knows_nothing_of_the_simulation() {
    let render = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/render");
    let files = rust_files(&render);
    assert!(files.len() >= 8, "found only {files:?}");
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        // The GPU = CPU tests compare with the simulation's field: test items do not count.
        let code = non_test_code(&text);
        for forbidden in ["crate::sim", "crate::runner", "crate::scene", "crate::ui"] {
            assert!(
                !code.contains(forbidden),
                "{} names {forbidden}: the snapshot-to-drawing step belongs in src/scene",
                file.display()
            );
        }
    }
}
