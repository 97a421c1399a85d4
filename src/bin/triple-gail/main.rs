//! `triple-gail`: the native command-line program for full-size experiments.
//! The only clap code; every command calls the core library and prints JSON with `--json`.

#[cfg(not(target_arch = "wasm32"))]
mod args;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod dagger_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod data_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod experiment_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod rts_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod sweep_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod train_cmd;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
