//! `--help` tells a user what they need without the README: where the
//! built-in names are listed, every output a command writes, every value an
//! option takes.

use clap::{CommandFactory as _, Parser as _};
use flockfield::cli::Cli;

/// The long help of `flockfield NAME`, as `flockfield NAME --help` prints it.
fn help_of(name: &str) -> String {
    let mut command = Cli::command();
    command
        .find_subcommand_mut(name)
        .unwrap_or_else(|| panic!("no subcommand {name}"))
        .render_long_help()
        .to_string()
}

/// Bug: `run --help` named 4 of the 16 built-ins and nothing said where the
/// rest are.
#[test]
fn bug_run_help_named_only_some_built_ins() {
    for name in ["run", "simulate", "render", "figures", "report", "sweep"] {
        let help = help_of(name);
        assert!(
            help.contains("`flockfield scenarios`"),
            "`{name} --help` does not point to `flockfield scenarios`:\n{help}"
        );
    }
}

/// Bug: `render`'s description omitted the MP4 it writes with `--mp4`.
#[test]
fn bug_render_help_omitted_mp4() {
    let mut top = Cli::command();
    let summary = top.render_help().to_string();
    let line = summary
        .lines()
        .find(|line| line.trim_start().starts_with("render"))
        .unwrap();
    for output in ["PNG", "GIF", "MP4"] {
        assert!(
            line.contains(output),
            "`render` in `flockfield --help` omits {output}: {line}"
        );
    }
    assert!(help_of("render").contains("MP4"));
}

/// Bug: `generate --layout` did not list its values.
#[test]
fn bug_generate_layout_did_not_list_its_values() {
    let help = help_of("generate");
    let layout = &help[help.find("--layout").unwrap()..];
    let layout = &layout[..layout.find("\n  --").unwrap_or(layout.len())];
    for value in ["lattice", "ring", "wedge", "packed"] {
        assert!(
            layout.contains(value),
            "--layout's help lacks {value}:\n{layout}"
        );
    }
    // And a wrong value is refused with the list.
    let error = Cli::try_parse_from([
        "flockfield",
        "generate",
        "--layout",
        "spiral",
        "--out",
        "x.toml",
    ])
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("lattice") && error.contains("packed"),
        "{error}"
    );
}
