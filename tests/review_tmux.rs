//! End to end, through a real terminal: `saac review DIR` in a detached tmux server of its
//! own (own socket, fixed 160×48), driven with the keys an engineer presses: open the
//! newest log, scrub to its end, compare two runs, quit. The terminal must be given back.
//! Without tmux: fails on CI (CI set), skips with a message elsewhere.

mod common_review;

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common_review::{logged_run, MINUTE_NS, START_NS};
use saac_console::cycle::ControllerKind;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

/// A tmux server on its own socket, killed on drop (also when the test fails).
struct Tmux {
    socket: String,
}

impl Tmux {
    fn start(name: &str, command: &str, cwd: &Path) -> Option<Tmux> {
        let have = Command::new("tmux")
            .arg("-V")
            .output()
            .is_ok_and(|o| o.status.success());
        if !have {
            assert!(
                std::env::var_os("CI").is_none(),
                "CI is set but tmux is not installed"
            );
            eprintln!("skipped: tmux is not installed");
            return None;
        }
        let t = Tmux {
            socket: format!("saac-review-{name}-{}", std::process::id()),
        };
        let out = t.run(&[
            "new-session",
            "-d",
            "-s",
            "saac",
            "-x",
            "160",
            "-y",
            "48",
            "-c",
            cwd.to_str().unwrap(),
            command,
        ]);
        assert!(
            out.status.success(),
            "tmux: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        Some(t)
    }

    fn run(&self, args: &[&str]) -> Output {
        Command::new("tmux")
            // No user configuration: the same server everywhere.
            .args(["-L", &self.socket, "-f", "/dev/null"])
            .args(args)
            .env_remove("TMUX")
            .output()
            .unwrap()
    }

    fn screen(&self) -> String {
        String::from_utf8_lossy(&self.run(&["capture-pane", "-p", "-t", "saac"]).stdout).into_owned()
    }

    fn keys(&self, key: &str) {
        let out = self.run(&["send-keys", "-t", "saac", key]);
        assert!(out.status.success(), "send-keys {key}");
    }

    fn wait_for(&self, text: &str) -> String {
        let t0 = Instant::now();
        loop {
            let s = self.screen();
            if s.contains(text) {
                return s;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "{text:?} never showed; the screen:\n{s}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.run(&["kill-server"]);
    }
}

#[test]
fn an_engineer_reviews_and_compares_in_a_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    logged_run(d, "s1-saac.mcap", "paper-s1", None, &[], START_NS);
    logged_run(
        d,
        "s1-aac.mcap",
        "paper-s1",
        Some(ControllerKind::Aac),
        &[],
        START_NS + MINUTE_NS,
    );
    let done = d.join("done");
    // The shell reports the exit status once the review has given the terminal back.
    let command = format!(
        "{BIN} review {}; echo \"exit $?\" > {}; sleep 30",
        d.display(),
        done.display()
    );
    let Some(t) = Tmux::start("compare", &command, d) else {
        return;
    };
    t.wait_for("saac review");
    t.wait_for("2 logs");
    t.keys("Enter");
    t.wait_for("s1-aac.mcap │ paper-s1");
    t.wait_for("4000 periods");
    t.keys("End");
    t.wait_for("19.995 s");
    t.keys("q");
    t.wait_for("sorted by start");
    // Mark both, compare.
    t.keys("c");
    t.keys("Down");
    t.keys("Space");
    t.keys("C");
    let s = t.wait_for("A s1-aac.mcap vs B s1-saac.mcap");
    assert!(s.contains("MSE N²"), "{s}");
    t.keys("q");
    t.wait_for("sorted by start");
    t.keys("q");
    let t0 = Instant::now();
    let status = loop {
        if let Ok(s) = std::fs::read_to_string(&done) {
            break s;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the review did not quit:\n{}",
            t.screen()
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    assert_eq!(status.trim(), "exit 0");
    // The alternate screen is left: the shell's screen is back, without the review.
    let s = t.screen();
    assert!(!s.contains("sorted by start"), "{s}");
}
