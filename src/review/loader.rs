//! Loads a log on a thread of its own and hands its periods over as they are read, so
//! that the start of an hour-long run is on screen while the rest is still loading.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::time::{Duration, Instant};

use crate::cycle::Cycle;
use crate::log::{read_log_with_progress, LogError};
use crate::review::run::{Finished, RunData};

/// Periods go over in batches of at least this many, or after this long: few messages,
/// yet the screen follows the load.
const BATCH_CYCLES: usize = 8192;
const BATCH_EVERY: Duration = Duration::from_millis(50);

enum Msg {
    Cycles { cycles: Vec<Cycle>, read: u64, len: u64 },
    Done(Result<(Vec<Cycle>, Box<Finished>), String>),
}

/// What a load is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Loading,
    Loaded,
    /// One line: why the file cannot be opened.
    Failed(String),
}

pub struct Loader {
    rx: Receiver<Msg>,
    path: PathBuf,
}

/// Why a log cannot be read, without its path (the screen shows the file's name).
pub fn reason(e: &LogError) -> String {
    match e {
        LogError::Io { cause, .. } => cause.to_string(),
        LogError::Write { cause, .. } => crate::log::mcap_reason(cause),
        LogError::Encode(e) => e.to_string(),
        LogError::NotSaac { reason, .. } => format!("not a saac log: {reason}"),
        LogError::Damaged {
            reason, offset, len, ..
        } => format!("damaged at byte {offset} of {len}: {reason}"),
        LogError::Invalid { reason, .. } => reason.clone(),
    }
}

/// Starts reading `path` (tolerantly: a damaged log gives what precedes the damage).
pub fn spawn(path: &Path) -> Loader {
    let (tx, rx) = mpsc::channel();
    let p = path.to_path_buf();
    let batches = tx.clone();
    let work = move || {
        if p.is_dir() {
            return Err("a folder, not a log file".to_string());
        }
        let mut sent = 0usize;
        let mut last = Instant::now();
        let contents = read_log_with_progress(&p, true, &mut |read, len, cycles| {
            let fresh = cycles.len().saturating_sub(sent);
            if fresh > 0 && (sent == 0 || fresh >= BATCH_CYCLES || last.elapsed() >= BATCH_EVERY) {
                // A closed channel (the viewer went away) costs nothing but this copy.
                let _ = batches.send(Msg::Cycles {
                    cycles: cycles[sent..].to_vec(),
                    read,
                    len,
                });
                sent = cycles.len();
                last = Instant::now();
            }
        })
        .map_err(|e| reason(&e))?;
        if contents.cycles.is_empty() {
            return Err(contents.recovered_note.map_or_else(
                || "the log holds no periods".into(),
                |n| format!("no periods to show: {n}"),
            ));
        }
        let finished = Finished::of(&contents);
        Ok((contents.cycles, Box::new(finished)))
    };
    let spawned = std::thread::Builder::new()
        .name("saac-review-load".into())
        .spawn({
            let tx2 = tx.clone();
            move || {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work))
                    .unwrap_or_else(|_| Err("the log reader failed (a bug): please report this file".into()));
                let _ = tx2.send(Msg::Done(result));
            }
        });
    if let Err(e) = spawned {
        let _ = tx.send(Msg::Done(Err(format!("cannot start the loader: {e}"))));
    }
    Loader {
        rx,
        path: path.to_path_buf(),
    }
}

impl Loader {
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Takes what has arrived into `run`.
    pub fn poll(&self, run: &mut RunData) -> Status {
        loop {
            match self.rx.try_recv() {
                Ok(m) => {
                    if let Some(s) = apply(m, run) {
                        return s;
                    }
                }
                Err(TryRecvError::Empty) => return Status::Loading,
                Err(TryRecvError::Disconnected) => {
                    return Status::Failed("the loader stopped without a result".into())
                }
            }
        }
    }

    /// Waits for the end of the load (tests, the bench, a compare that needs the whole run).
    pub fn wait(&self, run: &mut RunData) -> Status {
        loop {
            match self.rx.recv() {
                Ok(m) => {
                    if let Some(s) = apply(m, run) {
                        return s;
                    }
                }
                Err(_) => return Status::Failed("the loader stopped without a result".into()),
            }
        }
    }
}

fn apply(m: Msg, run: &mut RunData) -> Option<Status> {
    match m {
        Msg::Cycles { cycles, read, len } => {
            run.append(&cycles);
            run.progress = (read, len);
            None
        }
        Msg::Done(Ok((all, finished))) => {
            run.finish(all, *finished);
            Some(Status::Loaded)
        }
        Msg::Done(Err(why)) => Some(Status::Failed(why)),
    }
}
