//! every live parameter has one declaration (`sim::params::spec`),
//! and forgetting it — or its panel row — fails here: every key that
//! `SimParams` serialises is declared, every declaration names a real key
//! with the default `SimParams` has, and the panel shows a widget for each.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use flockfield::runner::{SimRunner, SimSnapshot};
use flockfield::sim::params::spec::{self, ParamSpec, Slot};
use flockfield::sim::{FormationPreset, SimParams};
use flockfield::ui::{UiState, panel_ui};

/// Every key of `[params]` as a scenario file writes it, with the optional
/// lists filled in so that they are written too.
fn serialised_keys() -> Vec<String> {
    let mut params = SimParams::default();
    params.formation.offsets = vec![[1.0, 2.0]];
    params.formation.angles_deg = Some(vec![10.0]);
    // The parking mode and the slide's table are left out at their defaults.
    params.parking = flockfield::sim::parking::ParkingMode::Slide;
    params.slide.distance = 5.0;
    let value = toml::Value::try_from(&params).unwrap();
    let mut keys = Vec::new();
    collect(&value, "", &mut keys);
    keys
}

/// Leaf keys below `prefix`; a declared key (spec or other) is a leaf even if its value is a table.
fn collect(value: &toml::Value, prefix: &str, keys: &mut Vec<String>) {
    let declared = spec::find(prefix).is_some() || spec::OTHER_KEYS.contains(&prefix);
    match value {
        toml::Value::Table(table) if !declared => {
            for (key, value) in table {
                let path = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                collect(value, &path, keys);
            }
        }
        _ => keys.push(prefix.to_owned()),
    }
}

#[test]
fn every_serialised_key_is_declared() {
    let keys = serialised_keys();
    assert!(keys.len() >= 25, "{keys:?}");
    let undeclared: Vec<&String> = keys
        .iter()
        .filter(|key| spec::find(key).is_none() && !spec::OTHER_KEYS.contains(&key.as_str()))
        .collect();
    assert!(
        undeclared.is_empty(),
        "{undeclared:?} have no declaration in sim::params::spec (LIVE or OTHER_KEYS)"
    );
    // And nothing is declared that does not exist.
    for declared in spec::LIVE
        .iter()
        .map(|s| s.key)
        .chain(spec::OTHER_KEYS.iter().copied())
    {
        assert!(
            keys.iter().any(|key| key == declared),
            "`{declared}` is declared but SimParams has no such key"
        );
    }
}

#[test]
fn every_declaration_is_the_default_and_valid() {
    let params = SimParams::default();
    for param in spec::LIVE {
        match param.slot {
            Slot::Scalar { get, .. } => {
                assert_eq!(*get(&params), param.default.scalar(), "{}", param.key);
                assert!(param.valid.accepts(*get(&params)), "{}", param.key);
                assert!(
                    param.panel.range.contains(get(&params)),
                    "{}: the default lies in the panel's range",
                    param.key
                );
            }
            Slot::Count { get, .. } => {
                assert_eq!(
                    *get(&params) as f64,
                    param.default.scalar(),
                    "{}",
                    param.key
                );
            }
            Slot::PerBoid { get, .. } => {
                assert_eq!(*get(&params), param.default.per_boid(), "{}", param.key);
            }
            Slot::PerPair { get, .. } => {
                assert_eq!(*get(&params), param.default.per_pair(), "{}", param.key);
            }
        }
        assert!(
            !param.meaning.is_empty() && !param.label.is_empty(),
            "{}",
            param.key
        );
    }
    params
        .validate(10)
        .expect("the declared defaults are valid");
}

struct Panel {
    state: UiState,
    snapshot: SimSnapshot,
}

/// The widget labels of a spec's row: `label` for a number, `label (all)` for a list.
fn label_of(param: &ParamSpec) -> String {
    match param.slot {
        Slot::Scalar { .. } | Slot::Count { .. } => param.label.to_owned(),
        Slot::PerBoid { .. } | Slot::PerPair { .. } => format!("{} (all)", param.label),
    }
}

#[test]
fn the_panel_has_a_widget_for_every_declaration() {
    let mut missing = Vec::new();
    // The formation's rows depend on the preset: look at each preset that shows some.
    for preset in [
        FormationPreset::Arrowhead,
        FormationPreset::Circle,
        FormationPreset::Grid,
    ] {
        let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
        let snapshot = runner.snapshot();
        let mut state = UiState::default();
        state.sync(&snapshot);
        state.params.formation.preset = preset;
        let mut harness = Harness::builder()
            .with_size(egui::vec2(360.0, 3000.0))
            .build_ui_state(
                |ui, panel: &mut Panel| {
                    panel_ui(ui, &mut panel.state, &panel.snapshot);
                },
                Panel { state, snapshot },
            );
        harness.run();
        for header in ["Obstacles", "Body and integrator"] {
            harness.get_by_label(header).click();
            harness.run();
        }
        for param in spec::LIVE {
            let shown_here = match param.key {
                "formation.radius" => preset == FormationPreset::Circle,
                "formation.columns" => preset == FormationPreset::Grid,
                "formation.spacing" => preset != FormationPreset::Circle,
                _ => preset == FormationPreset::Arrowhead,
            };
            if shown_here
                && harness
                    .query_all_by_label(&label_of(param))
                    .next()
                    .is_none()
            {
                missing.push(format!("{} (label {:?})", param.key, label_of(param)));
            }
        }
    }
    assert!(missing.is_empty(), "no panel widget for {missing:?}");
}
