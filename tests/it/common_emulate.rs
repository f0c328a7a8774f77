//! `saac emulate --listen 127.0.0.1:0 --once` for a peer test: the port it listens on, and
//! once the client has gone, what the cell last held (its JSON line).

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, ChildStdout, Command, Stdio};
use std::time::{Duration, Instant};

pub struct Once {
    child: Child,
    out: BufReader<ChildStdout>,
    pub port: String,
}

impl Once {
    pub fn start(profile: &Path) -> Once {
        let mut child = Command::new(env!("CARGO_BIN_EXE_saac"))
            .args(["emulate", "--listen", "127.0.0.1:0", "--once", "--profile"])
            .arg(profile)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let mut first = String::new();
        out.read_line(&mut first).unwrap();
        let addr = first
            .split_whitespace()
            .find(|w| w.starts_with("127.0.0.1:"))
            .unwrap_or_else(|| panic!("no address in {first:?}"));
        let port = addr.rsplit(':').next().unwrap().to_string();
        Once { child, out, port }
    }

    /// The emulator exits once the client has gone (a bounded wait); its last line.
    pub fn held(mut self) -> serde_json::Value {
        let t0 = Instant::now();
        while self.child.try_wait().unwrap().is_none() {
            if t0.elapsed() > Duration::from_secs(10) {
                let _ = self.child.kill();
                panic!("saac emulate did not exit after the client left");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut rest = String::new();
        self.out.read_to_string(&mut rest).unwrap();
        json(rest.trim())
    }
}

pub fn json(line: &str) -> serde_json::Value {
    serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {line}"))
}
