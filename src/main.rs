//! The `flockfield` binary: parses the command line, sets up logging, runs.

use clap::Parser as _;

fn main() -> std::process::ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info"))
        .filter_module("wgpu_hal", log::LevelFilter::Error)
        .filter_module("naga", log::LevelFilter::Error)
        .format_timestamp(None)
        .init();
    let cli = flockfield::cli::Cli::parse();
    match flockfield::cli::run(cli) {
        Ok(code) => code,
        Err(error) => {
            log::error!("{error:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
