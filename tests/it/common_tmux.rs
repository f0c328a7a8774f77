//! A terminal program tested as a person uses it: the binary in a detached tmux server of
//! its own (own socket, no user configuration), keys typed with `send-keys`, the screen
//! read with `capture-pane`. Without tmux: fails on CI (CI set), ignored elsewhere (build.rs).

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use crate::common_console::wait_until;

/// A tmux server on its own socket, killed on drop (also when the test fails).
pub struct Tmux {
    socket: String,
}

impl Tmux {
    /// The tests that call this are ignored without tmux (build.rs's `saac_peer_tmux`),
    /// except on CI, where a missing tmux fails here.
    pub fn start(name: &str, command: &str, cwd: &Path) -> Tmux {
        let have = Command::new("tmux")
            .arg("-V")
            .output()
            .is_ok_and(|o| o.status.success());
        assert!(have, "tmux is not installed (.ci/run installs it)");
        let t = Tmux {
            socket: format!("saac-test-{name}-{}", std::process::id()),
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
        t
    }

    pub fn run(&self, args: &[&str]) -> Output {
        Command::new("tmux")
            // No user configuration: the same server everywhere.
            .args(["-L", &self.socket, "-f", "/dev/null"])
            .args(args)
            .env_remove("TMUX")
            .output()
            .unwrap()
    }

    pub fn screen(&self) -> String {
        String::from_utf8_lossy(&self.run(&["capture-pane", "-p", "-t", "saac"]).stdout).into_owned()
    }

    pub fn keys(&self, key: &str) {
        let out = self.run(&["send-keys", "-t", "saac", key]);
        assert!(out.status.success(), "send-keys {key}");
    }

    /// Wait until the screen shows `text`.
    pub fn wait_for(&self, text: &str, timeout_s: u64) -> String {
        self.wait_until(&format!("{text:?}"), timeout_s, |s| s.contains(text))
    }

    /// Wait until `done` holds for the screen; fails with the last screen after
    /// `timeout_s` (generous: it returns as soon as the screen shows it).
    pub fn wait_until(&self, what: &str, timeout_s: u64, mut done: impl FnMut(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            let s = self.screen();
            if done(&s) {
                return s;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(timeout_s),
                "{what} never showed; the screen:\n{s}"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Let `dt_s` pass in the run's own clock: the badge's time in the phase `from` shows
    /// (the host's load stretches wall time, not this).
    pub fn wait_run_time(&self, from: &str, dt_s: f64, timeout_s: u64) -> String {
        let t0 = phase_time_s(from).unwrap_or_else(|| panic!("no phase time on:\n{from}"));
        self.wait_until(&format!("{dt_s} s more in the phase"), timeout_s, |s| {
            phase_time_s(s).is_some_and(|t| t >= t0 + dt_s)
        })
    }

    /// q, and y if the console asks to retract first; returns once it retracts or has
    /// exited (the shell wrote `status`).
    pub fn quit(&self, status: &Path) {
        const ASK: &str = "Retract to the safe height and quit?";
        const RETRACTING: &str = "retracting to the safe height before quitting";
        self.keys("q");
        let s = self.wait_until("the quit's answer", 30, |s| {
            s.contains(ASK) || s.contains(RETRACTING) || status.exists()
        });
        if s.contains(ASK) {
            self.keys("y");
            self.wait_until("the retract", 30, |s| s.contains(RETRACTING) || status.exists());
        }
    }

    pub fn pane_pid(&self) -> i32 {
        let out = self.run(&["display-message", "-p", "-t", "saac", "#{pane_pid}"]);
        String::from_utf8_lossy(&out.stdout).trim().parse().unwrap()
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.run(&["kill-server"]);
    }
}

pub fn wait_file(path: &Path, timeout_s: u64) -> String {
    let mut text = String::new();
    wait_until(&format!("{}", path.display()), timeout_s, || {
        text = std::fs::read_to_string(path).unwrap_or_default();
        text.ends_with('\n')
    });
    text
}

/// The time in the shown phase on the badge ("TRACKING 9.3 s · force loop on").
pub fn phase_time_s(screen: &str) -> Option<f64> {
    let at = screen.find(" s · ")?;
    screen[..at].rsplit(' ').next()?.parse().ok()
}

/// Whether the process has gone (or is a zombie nobody reaped yet).
pub fn gone(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Err(_) => true,
        Ok(s) => s
            .rsplit(')')
            .next()
            .is_some_and(|rest| rest.trim_start().starts_with('Z')),
    }
}
