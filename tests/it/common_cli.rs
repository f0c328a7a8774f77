//! The `saac` binary run as a user runs it, from the crate's folder.

use std::process::{Command, Output};

pub const BIN: &str = env!("CARGO_BIN_EXE_saac");

/// `saac ARGS…`, run to its end, from the crate's folder (the profiles are relative).
pub fn saac(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("saac runs")
}
