//! Every profile in `tests/bad_profiles/` is refused with a one-line message that names
//! the file and contains the text of its `.expect` neighbour.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use saac_console::profile::{self, ProfileError};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_profiles")
}

/// Stems of the files with extension `ext`.
fn stems(ext: &str) -> BTreeSet<String> {
    std::fs::read_dir(dir())
        .expect("tests/bad_profiles is readable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(str::to_string))
        .collect()
}

/// Each bad profile with the text its error must contain.
fn cases() -> Vec<(PathBuf, String)> {
    stems("toml")
        .into_iter()
        .map(|stem| {
            let expect_path = dir().join(format!("{stem}.expect"));
            let expect = std::fs::read_to_string(&expect_path)
                .unwrap_or_else(|e| panic!("{}: {e}", expect_path.display()));
            let lines: Vec<&str> = expect.lines().collect();
            assert_eq!(lines.len(), 1, "{}: want one line", expect_path.display());
            assert!(!lines[0].trim().is_empty(), "{}: empty", expect_path.display());
            (dir().join(format!("{stem}.toml")), lines[0].to_string())
        })
        .collect()
}

#[test]
fn every_bad_profile_has_an_expect_and_vice_versa() {
    let toml = stems("toml");
    let expect = stems("expect");
    assert!(toml.len() >= 20, "only {} bad profiles", toml.len());
    let no_expect: Vec<_> = toml.difference(&expect).collect();
    let no_toml: Vec<_> = expect.difference(&toml).collect();
    assert!(no_expect.is_empty(), "no .expect for {no_expect:?}");
    assert!(no_toml.is_empty(), "no .toml for {no_toml:?}");
}

#[test]
fn every_bad_profile_is_refused_with_its_message() {
    let mut failures = Vec::new();
    for (path, expect) in cases() {
        let msg = match profile::load(&path) {
            Ok(_) => {
                failures.push(format!("{}: accepted", path.display()));
                continue;
            }
            Err(e) => e.to_string(),
        };
        let path_s = path.display().to_string();
        if msg.contains('\n') {
            failures.push(format!("{path_s}: message is not one line: {msg:?}"));
        }
        if !msg.starts_with(&path_s) {
            failures.push(format!("{path_s}: message does not start with the file: {msg}"));
        }
        if !msg.contains(&expect) {
            failures.push(format!("{path_s}:\n  got:  {msg}\n  want: {expect}"));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn a_missing_file_is_one_line_naming_it() {
    let path = dir().join("no-such-profile.toml");
    let e = profile::load(&path).expect_err("no such file");
    assert!(matches!(e, ProfileError::Io { .. }));
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "{msg:?}");
    assert!(
        msg.starts_with(&format!("{}: cannot read: ", path.display())),
        "{msg}"
    );
}

fn check_profile(path: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_saac"))
        .arg("check-profile")
        .arg(path)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the saac binary runs")
}

#[test]

fn the_cli_refuses_every_bad_profile_with_exit_2_and_one_line() {
    let mut failures = Vec::new();
    for (path, expect) in cases() {
        let out = check_profile(&path);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let p = path.display();
        if out.status.code() != Some(ProfileError::EXIT_STATUS) {
            failures.push(format!("{p}: exit status {:?}, want 2", out.status.code()));
        }
        // Exactly one line, with its newline.
        if stderr.lines().count() != 1 || !stderr.ends_with('\n') {
            failures.push(format!("{p}: stderr is not one line: {stderr:?}"));
        }
        if stderr.contains("panicked") || stderr.contains("backtrace") {
            failures.push(format!("{p}: panicked: {stderr:?}"));
        }
        if !stderr.contains(&expect) {
            failures.push(format!("{p}:\n  got:  {stderr}  want: {expect}"));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]

fn the_cli_accepts_a_shipped_profile() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/paper-s1.toml");
    let out = check_profile(&path);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}
