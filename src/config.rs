//! Scenario files: loading (strict, every problem named with its file and key),
//! saving (atomically) and the built-in scenarios embedded in the binary.
//!
//! The types themselves ([`Scenario`], [`SceneConfig`](crate::sim::SceneConfig),
//! [`SimParams`](crate::sim::SimParams)) live in
//! `sim`, which must not depend on file handling; this module is the boundary.

use std::path::{Path, PathBuf};

use serde::Deserialize as _;
use toml::de::{DeTable, DeValue};

use crate::sim::{Scenario, ValidScenario};

/// One problem of a scenario file: where, which key, what.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileProblem {
    /// 1-based line of the key in the file, when known.
    pub line: Option<usize>,
    /// The dotted key (`params.gains.alpha`, `scene.boids[3]`).
    pub key: String,
    /// What is wrong and how to fix it.
    pub message: String,
}

impl std::fmt::Display for FileProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line}: `{}` {}", self.key, self.message),
            None => write!(f, "`{}` {}", self.key, self.message),
        }
    }
}

/// Every problem of a file, in file order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FileProblems(pub Vec<FileProblem>);

impl std::fmt::Display for FileProblems {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (index, problem) in self.0.iter().enumerate() {
            if index > 0 {
                writeln!(f)?;
            }
            write!(f, "  - {problem}")?;
        }
        Ok(())
    }
}

impl FileProblems {
    /// The first problem on the first line (it alone says what is wrong), then
    /// the others, one a line: "line 59: `params.gains.beta` must be …".
    pub fn headline(&self) -> String {
        crate::sim::problem::headline(&self.0, "the scenario is not valid")
    }
}

/// What went wrong with a scenario file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: cannot read the scenario file: {error}{hint}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
        /// What else the name could mean (the built-in scenarios), or empty.
        hint: String,
    },
    /// The file is larger than any scenario ([`MAX_SCENARIO_BYTES`]).
    #[error(
        "{path}: is {} bytes or more; a scenario file may hold at most {MAX_SCENARIO_BYTES} bytes (2 MiB: a 1000-boid flock with per-boid gains takes ~100 kB); give tables as one number or one per boid",
        MAX_SCENARIO_BYTES + 1
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
    },
    /// The file is not TOML at all.
    #[error("{path}: not a TOML file: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line, column and a snippet.
        message: String,
    },
    /// The file parses but some keys or values are not valid.
    #[error("{path}: {}", problems.headline())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem, each with its line and key, in file order.
        problems: FileProblems,
    },
    /// The file could not be written.
    #[error("{path}: cannot write the scenario file: {error}{}", crate::io::write_hint(.error))]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The scenario could not be turned into TOML.
    #[error("cannot serialise the scenario: {0}")]
    Serialize(#[from] toml::ser::Error),
}

/// A scenario embedded in the binary.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinScenario {
    /// File name without `.toml`.
    pub name: &'static str,
    /// The file's text.
    pub text: &'static str,
}

/// The scenarios of `assets/scenarios/`, embedded so the binary runs from any directory.
pub const BUILTIN_SCENARIOS: [BuiltinScenario; 16] = [
    BuiltinScenario {
        name: "arrowhead",
        text: include_str!("../assets/scenarios/arrowhead.toml"),
    },
    BuiltinScenario {
        name: "circular",
        text: include_str!("../assets/scenarios/circular.toml"),
    },
    BuiltinScenario {
        name: "arrowhead-log",
        text: include_str!("../assets/scenarios/arrowhead-log.toml"),
    },
    BuiltinScenario {
        name: "circular-log",
        text: include_str!("../assets/scenarios/circular-log.toml"),
    },
    BuiltinScenario {
        name: "turn",
        text: include_str!("../assets/scenarios/turn.toml"),
    },
    BuiltinScenario {
        name: "turn-fixed",
        text: include_str!("../assets/scenarios/turn-fixed.toml"),
    },
    BuiltinScenario {
        name: "turn-leader",
        text: include_str!("../assets/scenarios/turn-leader.toml"),
    },
    BuiltinScenario {
        name: "handover",
        text: include_str!("../assets/scenarios/handover.toml"),
    },
    BuiltinScenario {
        name: "tunnel",
        text: include_str!("../assets/scenarios/tunnel.toml"),
    },
    BuiltinScenario {
        name: "crossing",
        text: include_str!("../assets/scenarios/crossing.toml"),
    },
    BuiltinScenario {
        name: "lane-merge",
        text: include_str!("../assets/scenarios/lane-merge.toml"),
    },
    BuiltinScenario {
        name: "park-sideways",
        text: include_str!("../assets/scenarios/park-sideways.toml"),
    },
    BuiltinScenario {
        name: "park-sideways-slide",
        text: include_str!("../assets/scenarios/park-sideways-slide.toml"),
    },
    BuiltinScenario {
        name: "turn-slide",
        text: include_str!("../assets/scenarios/turn-slide.toml"),
    },
    BuiltinScenario {
        name: "swarm-100",
        text: include_str!("../assets/scenarios/swarm-100.toml"),
    },
    BuiltinScenario {
        name: "swarm-1000",
        text: include_str!("../assets/scenarios/swarm-1000.toml"),
    },
];

/// The scenario the demo opens with.
pub const DEFAULT_SCENARIO: &str = "arrowhead";

/// A built-in scenario by name, validated.
pub fn builtin(name: &str) -> Option<Result<ValidScenario, ConfigError>> {
    BUILTIN_SCENARIOS
        .iter()
        .find(|builtin| builtin.name == name)
        .map(|builtin| {
            parse(
                builtin.text,
                Path::new(&format!("<built-in {}.toml>", builtin.name)),
            )
        })
}

/// Parses and validates scenario text; `path` names it in errors. Every
/// problem of the file is reported at once, in file order: each key that does
/// not deserialise (unknown, wrong type) is set aside and the rest read again,
/// then the values that did are validated.
pub fn parse(text: &str, path: &Path) -> Result<ValidScenario, ConfigError> {
    if text.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(ConfigError::TooLarge {
            path: path.to_owned(),
        });
    }
    let mut tree = DeTable::parse(text).map_err(|error| ConfigError::Syntax {
        path: path.to_owned(),
        message: shorten_lines(&error.to_string(), MAX_MESSAGE_LINE),
    })?;
    let mut problems = Vec::new();
    let scenario = loop {
        match Scenario::deserialize(toml::de::Deserializer::from(tree.clone())) {
            Ok(scenario) => break Some(scenario),
            Err(error) => {
                let at = error.span().map(|span| span.start);
                let removed = at.and_then(|at| remove_entry_at(tree.get_mut(), at));
                let key = removed.clone().unwrap_or_else(|| "?".to_owned());
                let written = error
                    .span()
                    .and_then(|span| text.get(span))
                    .map(|value| shorten_lines(value.lines().next().unwrap_or_default(), 40));
                problems.push(FileProblem {
                    line: at.map(|at| line_of(text, at)),
                    message: explain_parse_error(&key, error.message(), written.as_deref()),
                    key,
                });
                if removed.is_none() || problems.len() > MAX_PARSE_PROBLEMS {
                    break None;
                }
            }
        }
    };
    let source = path.display().to_string();
    let defaults = defaults_taken(tree.get_ref());
    match scenario
        .as_ref()
        .map(|scenario| scenario.validate_from(&source))
    {
        Some(Ok(mut valid)) if problems.is_empty() => {
            valid.defaults_taken = defaults.iter().map(|d| d.note.to_owned()).collect();
            return Ok(valid);
        }
        Some(Err(validation)) => {
            for problem in validation.0 {
                let at = span_of_key(tree.get_ref(), &problem.key);
                // A problem with a value the file never wrote says so.
                let mut message = problem.message.clone();
                for default in defaults
                    .iter()
                    .filter(|d| d.concerns(&problem.key, &problem.message))
                {
                    message.push_str(&format!(" ({})", default.note));
                }
                problems.push(FileProblem {
                    line: at.map(|at| line_of(text, at)),
                    key: problem.key,
                    message,
                });
            }
        }
        _ => {}
    }
    // File order; problems without a line go last, in the order found.
    problems.sort_by_key(|problem| problem.line.unwrap_or(usize::MAX));
    Err(ConfigError::Invalid {
        path: path.to_owned(),
        problems: FileProblems(problems),
    })
}

/// A list-valued key that defaults to Table 1's value, which a newcomer's
/// file may leave out without meaning it.
struct ListDefault {
    /// Its dotted key.
    key: &'static str,
    /// A word a problem about it contains ("obstacle").
    word: &'static str,
    /// What the loader says when the file leaves it out.
    note: &'static str,
}

/// The list-valued keys with Table 1 defaults.
const LIST_DEFAULTS: [ListDefault; 2] = [
    ListDefault {
        key: "scene.boids",
        word: "boid",
        note: "no `scene.boids`: using Table 1's ten boids; list the boids' start states to fly others",
    },
    ListDefault {
        key: "params.obstacles",
        word: "obstacle",
        note: "no `params.obstacles`: using Table 1's two disks; write `obstacles = []` for none",
    },
];

impl ListDefault {
    /// Whether a problem (its key and message) is about this defaulted value.
    fn concerns(&self, key: &str, message: &str) -> bool {
        key.starts_with(self.key) || message.contains(self.word)
    }
}

/// The list-valued keys `table` leaves out, which take Table 1's values.
fn defaults_taken(table: &DeTable<'_>) -> Vec<&'static ListDefault> {
    LIST_DEFAULTS
        .iter()
        .filter(|default| !has_key(table, default.key))
        .collect()
}

/// Whether the dotted `key` (tables only, no indices) is written in `table`.
fn has_key(table: &DeTable<'_>, key: &str) -> bool {
    let mut table = Some(table);
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let Some((_, value)) = table.and_then(|t| t.iter().find(|(k, _)| k.get_ref() == part))
        else {
            return false;
        };
        if parts.peek().is_none() {
            return true;
        }
        table = match value.get_ref() {
            DeValue::Table(inner) => Some(inner),
            _ => None,
        };
    }
    false
}

/// Keys set aside before giving up (a file this broken is not worth more).
const MAX_PARSE_PROBLEMS: usize = 64;

/// 1-based line of byte `at` of `text`.
fn line_of(text: &str, at: usize) -> usize {
    text.get(..at)
        .map_or(0, |before| before.matches('\n').count())
        + 1
}

fn span_contains(span: std::ops::Range<usize>, at: usize) -> bool {
    span.start <= at && at < span.end.max(span.start + 1)
}

/// One step of a path into the tree: a key, or an array index.
#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

/// The path of the deepest key whose key or value spans byte `at`. Every
/// table is searched: a table made by a `[header]` does not span its keys.
fn entry_path_at(table: &DeTable<'_>, at: usize, path: &mut Vec<Step>, best: &mut Vec<Step>) {
    for (key, value) in table.iter() {
        path.push(Step::Key(key.get_ref().to_string()));
        if (span_contains(key.span(), at) || span_contains(value.span(), at))
            && path.len() > best.len()
        {
            best.clone_from(path);
        }
        match value.get_ref() {
            DeValue::Table(inner) => entry_path_at(inner, at, path, best),
            DeValue::Array(array) => {
                for (index, item) in array.iter().enumerate() {
                    if let DeValue::Table(inner) = item.get_ref() {
                        path.push(Step::Index(index));
                        entry_path_at(inner, at, path, best);
                        path.pop();
                    }
                }
            }
            _ => {}
        }
        path.pop();
    }
}

/// Removes the deepest key that spans byte `at`; returns its dotted path.
fn remove_entry_at(table: &mut DeTable<'_>, at: usize) -> Option<String> {
    let mut best = Vec::new();
    entry_path_at(table, at, &mut Vec::new(), &mut best);
    let (Step::Key(last), parents) = best.split_last()? else {
        return None;
    };
    let parent = table_at(table, parents)?;
    let key = parent.iter().find(|(k, _)| k.get_ref() == last)?.0.clone();
    parent.remove(&key)?;
    Some(dotted(&best))
}

/// The table that `steps` lead to.
fn table_at<'a, 'i>(table: &'a mut DeTable<'i>, steps: &[Step]) -> Option<&'a mut DeTable<'i>> {
    let Some((first, rest)) = steps.split_first() else {
        return Some(table);
    };
    let Step::Key(name) = first else {
        return None;
    };
    let key = table.iter().find(|(k, _)| k.get_ref() == name)?.0.clone();
    match (table.get_mut(&key)?.get_mut(), rest.split_first()) {
        (DeValue::Table(inner), _) => table_at(inner, rest),
        (DeValue::Array(array), Some((Step::Index(index), rest))) => {
            match array.get_mut(*index)?.get_mut() {
                DeValue::Table(inner) => table_at(inner, rest),
                _ => None,
            }
        }
        _ => None,
    }
}

/// `params.obstacles[0].radius` from its steps.
fn dotted(steps: &[Step]) -> String {
    let mut text = String::new();
    for step in steps {
        match step {
            Step::Key(name) if text.is_empty() => text.push_str(name),
            Step::Key(name) => {
                text.push('.');
                text.push_str(name);
            }
            Step::Index(index) => text.push_str(&format!("[{index}]")),
        }
    }
    text
}

/// Where the dotted `key` (`params.obstacles[0].radius`, `scene.boids[3]`)
/// starts in the file; the deepest part of it that exists.
fn span_of_key(table: &DeTable<'_>, key: &str) -> Option<usize> {
    let mut current: Option<&DeValue<'_>>;
    let mut found = None;
    let mut table = Some(table);
    for part in key.split('.') {
        let (name, indices) = match part.split_once('[') {
            Some((name, rest)) => (name, Some(rest)),
            None => (part, None),
        };
        let (entry_key, value) = table?.iter().find(|(k, _)| k.get_ref() == name)?;
        found = Some(entry_key.span().start);
        current = Some(value.get_ref());
        for index in indices
            .into_iter()
            .flat_map(|rest| rest.split('['))
            .filter_map(|index| index.trim_end_matches(']').parse::<usize>().ok())
        {
            let DeValue::Array(array) = current? else {
                return found;
            };
            let item = array.get(index)?;
            found = Some(item.span().start);
            current = Some(item.get_ref());
        }
        table = match current {
            Some(DeValue::Table(inner)) => Some(inner),
            _ => None,
        };
    }
    found
}

/// Loads a scenario: a file path, or the name of a built-in scenario
/// (`arrowhead`, `circular`, …) when no such file exists.
pub fn load(path: &Path) -> Result<ValidScenario, ConfigError> {
    match read_bounded(path) {
        Ok(Some(text)) => parse(&text, path),
        Ok(None) => Err(ConfigError::TooLarge {
            path: path.to_owned(),
        }),
        Err(error) => {
            let name = path.to_str().unwrap_or_default();
            let not_found = error.kind() == std::io::ErrorKind::NotFound;
            match builtin(name) {
                Some(result) if not_found => result,
                _ => Err(ConfigError::Read {
                    path: path.to_owned(),
                    hint: if not_found {
                        builtin_hint(name)
                    } else {
                        String::new()
                    },
                    error,
                }),
            }
        }
    }
}

/// Longest line of a parser message shown: the parser quotes the offending
/// line, which in a mangled file can be 100 kB (a value nested 20 000 deep).
const MAX_MESSAGE_LINE: usize = 200;

/// `message` with every line longer than `most` characters cut there.
fn shorten_lines(message: &str, most: usize) -> String {
    message
        .lines()
        .map(|line| match line.char_indices().nth(most) {
            Some((cut, _)) => format!("{}… (line shortened)", &line[..cut]),
            None => line.to_owned(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Largest scenario file read (bytes). TOML is parsed at ~4 MB/s with every
/// span kept, so this bounds a refusal to well under a second and its memory
/// to ~200 MB, whatever the file; a 10⁶-boid file (27 MB) is refused unread.
pub const MAX_SCENARIO_BYTES: u64 = 2 * 1024 * 1024;

/// The file's text, or `None` when it is larger than [`MAX_SCENARIO_BYTES`]
/// (read no further than that, so a pipe or /dev/zero is refused too).
fn read_bounded(path: &Path) -> std::io::Result<Option<String>> {
    use std::io::Read as _;
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENARIO_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Ok(None);
    }
    String::from_utf8(bytes).map(Some).map_err(|error| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "it is not UTF-8 text (byte {} is not valid); save it as UTF-8",
                error.utf8_error().valid_up_to()
            ),
        )
    })
}

/// "; it is not a built-in scenario either (built-ins: arrowhead, …): did you
/// mean `arrowhead`?" for a name that is not a file.
fn builtin_hint(name: &str) -> String {
    let names: Vec<&str> = BUILTIN_SCENARIOS.iter().map(|b| b.name).collect();
    let stem = Path::new(name)
        .file_stem()
        .and_then(|stem| stem.to_str())
        .unwrap_or(name);
    let nearest = names
        .iter()
        .map(|candidate| (strsim::levenshtein(stem, candidate), *candidate))
        .min()
        .filter(|(distance, candidate)| *distance <= 3.max(candidate.len() / 3));
    let mut hint = format!(
        "; it is not a built-in scenario either (built-ins: {})",
        names.join(", ")
    );
    if let Some((_, candidate)) = nearest {
        hint.push_str(&format!(": did you mean `{candidate}`?"));
    }
    hint
}

/// The scenario as TOML that [`parse`] reads back to an equal scenario.
pub fn to_toml(scenario: &Scenario) -> Result<String, ConfigError> {
    Ok(toml::to_string_pretty(scenario)?)
}

/// The scenario as TOML with only what differs from the defaults in
/// `[params]` (a key left out is read back as its default, so the file reads
/// back to an equal scenario): what the window's Save writes, a file a
/// person reads without the forty keys they never set.
pub fn to_toml_set(scenario: &Scenario) -> Result<String, ConfigError> {
    let mut value = toml::Table::try_from(scenario)?;
    let defaults = toml::Table::try_from(crate::sim::SimParams::default())?;
    if let Some(toml::Value::Table(params)) = value.get_mut("params") {
        drop_defaults(params, &defaults);
        if params.is_empty() {
            // Every parameter is the default: no empty `[params]` header.
            value.remove("params");
        }
    }
    Ok(toml::to_string_pretty(&value)?)
}

/// Removes from `table` every entry equal to `defaults`' (tables entry by
/// entry, so `[params.limits]` keeps only the limit that was changed).
fn drop_defaults(table: &mut toml::Table, defaults: &toml::Table) {
    table.retain(|key, value| match (value, defaults.get(key)) {
        // A `{ leader = …, followers = … }` value is one value, kept whole:
        // without its default half it would not load.
        (toml::Value::Table(inner), Some(toml::Value::Table(default)))
            if !(inner.contains_key("leader") && inner.contains_key("followers")) =>
        {
            drop_defaults(inner, default);
            !inner.is_empty()
        }
        (value, Some(default)) => value != default,
        (_, None) => true,
    });
}

/// [`save`] of [`to_toml_set`]: only the values that differ from the defaults.
pub fn save_set(scenario: &Scenario, path: &Path) -> Result<(), ConfigError> {
    write_text(&to_toml_set(scenario)?, path)
}

/// Writes `text` to `path` through a temporary file and a rename.
fn write_text(text: &str, path: &Path) -> Result<(), ConfigError> {
    crate::io::write_atomically(path, text.as_bytes()).map_err(|error| ConfigError::Write {
        path: path.to_owned(),
        error,
    })
}

/// Writes the scenario to `path` through a temporary file and a rename, so a
/// failed write never leaves a half file under the final name.
pub fn save(scenario: &Scenario, path: &Path) -> Result<(), ConfigError> {
    write_text(&to_toml(scenario)?, path)
}

/// The deserialiser's message for `key`, in words: serde's own
/// ("invalid type: string \"fast\", expected f64", "unknown variant `rk99`,
/// expected one of …", toml's "wanted string or table") names Rust types and
/// enum machinery; this says what the key must be, what it got, and the
/// nearest valid name. `written` is the value as the file has it.
fn explain_parse_error(key: &str, message: &str, written: Option<&str>) -> String {
    let message = message.lines().next().unwrap_or_default().trim();
    if let Some(rest) = message.strip_prefix("invalid type: ")
        && let Some((got, expected)) = rest.split_once(", expected ")
    {
        return format!(
            "must be {}; got {}",
            expected_in_words(expected),
            found_in_words(got)
        );
    }
    if let Some(rest) = message.strip_prefix("unknown variant `")
        && let Some((got, expected)) = rest.split_once("`, expected ")
    {
        let names = backticked(expected);
        return format!(
            "must be one of {}; got \"{got}\"{}",
            quoted_list(&names),
            did_you_mean(got, &names)
        );
    }
    if let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((got, expected)) = rest.split_once("`, expected ")
    {
        let names = backticked(expected);
        return format!(
            "is not a key here{}; the keys here are {}",
            did_you_mean(got, &names),
            quoted_list(&names)
        );
    }
    if let Some(rest) = message.strip_prefix("missing field `") {
        let field = rest.trim_end_matches('`');
        return format!("needs `{field}` too");
    }
    if message == "wanted string or table" {
        let last = key.rsplit('.').next().unwrap_or(key);
        let got = written.map_or_else(|| "another kind of value".to_owned(), str::to_owned);
        return match choices_of(last) {
            Some(names) => format!(
                "must be one of {} (a name in quotes); got {got}",
                quoted_list(&names)
            ),
            None => format!("must be a name in quotes; got {got}"),
        };
    }
    message.to_owned()
}

/// The names of the choices a key with this last segment takes, if it is one of
/// the scenario's named choices.
fn choices_of(last_key: &str) -> Option<Vec<String>> {
    use crate::sim::params::FormationRotate;
    use crate::sim::{Attraction, FormationPreset, Method};
    let names: Vec<&str> = match last_key {
        "attraction" => Attraction::ALL.iter().map(|a| a.name()).collect(),
        "method" => Method::ALL.iter().map(|m| m.name()).collect(),
        "preset" => FormationPreset::ALL.iter().map(|p| p.name()).collect(),
        "rotate" => FormationRotate::ALL.iter().map(|r| r.name()).collect(),
        _ => return None,
    };
    Some(names.into_iter().map(str::to_owned).collect())
}

/// What serde expected, in words: "f64" is "a number".
fn expected_in_words(expected: &str) -> String {
    match expected {
        "f64" | "f32" => "a number".to_owned(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number ≥ 0".to_owned(),
        "i64" | "i32" => "a whole number".to_owned(),
        "a boolean" => "true or false".to_owned(),
        "a string" => "text in quotes".to_owned(),
        "a sequence" => "a list [ … ]".to_owned(),
        other if other.starts_with("struct ") => "a table { … }".to_owned(),
        other => other.to_owned(),
    }
}

/// What serde found, in words: "string \"fast\"" is "the string \"fast\"".
fn found_in_words(got: &str) -> String {
    let unquote = |text: &str| text.trim_matches('`').to_owned();
    if let Some(text) = got.strip_prefix("string ") {
        format!("the string {text}")
    } else if let Some(number) = got
        .strip_prefix("integer ")
        .or_else(|| got.strip_prefix("floating point "))
    {
        format!("the number {}", unquote(number))
    } else if let Some(value) = got.strip_prefix("boolean ") {
        unquote(value)
    } else if got == "sequence" {
        "a list".to_owned()
    } else if got == "map" {
        "a table".to_owned()
    } else {
        got.to_owned()
    }
}

/// The names between backticks in serde's "`a`, `b` or `c`".
fn backticked(list: &str) -> Vec<String> {
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect()
}

/// `"a", "b", "c"`.
fn quoted_list(names: &[String]) -> String {
    names
        .iter()
        .map(|name| format!("\"{name}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// " (did you mean \"alpha\"?)" for a near name, else empty.
fn did_you_mean(got: &str, names: &[String]) -> String {
    names
        .iter()
        .map(|name| (strsim::levenshtein(got, name), name))
        .min()
        .filter(|(distance, name)| *distance <= 2.max(name.len() / 3))
        .map(|(_, name)| format!(" (did you mean \"{name}\"?)"))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_is_valid_and_round_trips() {
        for builtin in BUILTIN_SCENARIOS {
            let valid = parse(builtin.text, Path::new(builtin.name)).unwrap();
            let text = to_toml(&valid.scenario).unwrap();
            let again = parse(&text, Path::new("again")).unwrap();
            assert_eq!(again.scenario, valid.scenario, "{}", builtin.name);
        }
    }

    #[test]
    fn default_scenario_is_the_arrowhead_file() {
        let file = builtin(DEFAULT_SCENARIO).unwrap().unwrap();
        let mut scenario = crate::sim::Scenario::default();
        scenario.scene.description = file.scenario.scene.description.clone();
        assert_eq!(file.scenario, scenario);
    }

    #[test]
    fn a_file_saved_with_only_what_was_set_reloads_the_same_and_names_no_default() {
        for builtin in BUILTIN_SCENARIOS {
            let valid = parse(builtin.text, Path::new(builtin.name)).unwrap();
            let text = to_toml_set(&valid.scenario).unwrap();
            let again = parse(&text, Path::new("again")).unwrap();
            assert_eq!(again.scenario, valid.scenario, "{}", builtin.name);
        }
        // Table 1 is every default: its boids and its name, no `[params]` at all.
        let text = to_toml_set(&crate::sim::Scenario::default()).unwrap();
        assert!(!text.contains("[params"), "{text}");
        // Random scenarios (any boids, disks, walls, per-boid gains, parking).
        for seed in 1..=40 {
            for parking in [
                crate::sim::parking::ParkingMode::Paper,
                crate::sim::parking::ParkingMode::Slide,
            ] {
                let spec = crate::sim::random::RandomSpec {
                    parking,
                    ..Default::default()
                };
                let scenario = crate::sim::random::random_scenario(seed, spec).unwrap();
                let text = to_toml_set(&scenario).unwrap();
                let again = parse(&text, Path::new("again")).unwrap();
                assert_eq!(again.scenario, scenario, "seed {seed}\n{text}");
            }
        }
        let mut faster = crate::sim::Scenario::default();
        faster.params.limits.v_max = 4.0;
        let text = to_toml_set(&faster).unwrap();
        assert!(text.contains("[params.limits]\nv_max = 4.0\n"), "{text}");
        assert!(!text.contains("rho_min"), "{text}");
    }
}
