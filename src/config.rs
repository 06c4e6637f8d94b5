//! Scenario files: loading (strict, every problem named with its file and key),
//! saving (atomically) and the built-in scenarios embedded in the binary.
//!
//! The types themselves ([`Scenario`], [`SceneConfig`](crate::sim::SceneConfig),
//! [`SimParams`](crate::sim::SimParams)) live in
//! `sim`, which must not depend on file handling; this module is the boundary.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::sim::{Problems, Scenario, ValidScenario};

/// What went wrong with a scenario file.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: cannot read the scenario file: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not TOML of the scenario format.
    #[error("{path}: not a valid scenario file: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line, column and key.
        message: String,
    },
    /// The file parses but its values are not valid.
    #[error("{path}: the scenario is not valid:\n{problems}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem, each with its key.
        problems: Problems,
    },
    /// The file could not be written.
    #[error("{path}: cannot write the scenario file: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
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
pub const BUILTIN_SCENARIOS: [BuiltinScenario; 4] = [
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

/// Parses and validates scenario text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<ValidScenario, ConfigError> {
    let scenario: Scenario = toml::from_str(text).map_err(|error| ConfigError::Parse {
        path: path.to_owned(),
        message: explain_parse_error(&error),
    })?;
    scenario
        .validate()
        .map_err(|problems| ConfigError::Invalid {
            path: path.to_owned(),
            problems,
        })
}

/// Loads a scenario: a file path, or the name of a built-in scenario
/// (`arrowhead`, `circular`, …) when no such file exists.
pub fn load(path: &Path) -> Result<ValidScenario, ConfigError> {
    match std::fs::read_to_string(path) {
        Ok(text) => parse(&text, path),
        Err(source) => {
            let name = path.to_str().unwrap_or_default();
            match builtin(name) {
                Some(result) if source.kind() == std::io::ErrorKind::NotFound => result,
                _ => Err(ConfigError::Read {
                    path: path.to_owned(),
                    source,
                }),
            }
        }
    }
}

/// The scenario as TOML that [`parse`] reads back to an equal scenario.
pub fn to_toml(scenario: &Scenario) -> Result<String, ConfigError> {
    Ok(toml::to_string_pretty(scenario)?)
}

/// Writes the scenario to `path` through a temporary file and a rename, so a
/// failed write never leaves a half file under the final name.
pub fn save(scenario: &Scenario, path: &Path) -> Result<(), ConfigError> {
    let text = to_toml(scenario)?;
    write_atomically(path, text.as_bytes()).map_err(|source| ConfigError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let mut file = tempfile::NamedTempFile::new_in(directory)?;
    file.write_all(bytes)?;
    file.persist(path).map_err(|error| error.error)?;
    Ok(())
}

/// The parser's message, with a hint where serde's own is terse.
fn explain_parse_error(error: &toml::de::Error) -> String {
    let message = error.to_string();
    let hint = if message.contains("untagged enum PerPair") {
        Some(
            "a gain is one number, a list with one number per boid, or a list of lists (one row per boid)",
        )
    } else if message.contains("untagged enum PerBoid") {
        Some("this value is one number for all boids, or a list with one number per boid")
    } else {
        None
    };
    match hint {
        Some(hint) => format!("{message}hint: {hint}"),
        None => message,
    }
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
}
