//! MCAP logs: schemas, writer, reader.
//!
//! One file per run: `/saac/cycle` carries one `Cycle` per control period, `/saac/event`
//! carries events as foxglove.Log, both JSON in zstd chunks, so Foxglove opens the file as is.

mod bounds;
pub mod cycle_json;
mod decode;
pub mod encode;
pub mod meta;
pub mod parallel;
pub mod reader;
pub mod schema;
pub mod writer;

use std::path::PathBuf;

pub use meta::RunMeta;
pub use parallel::read_log_parallel;
pub use reader::{read_log, read_log_with_progress, LogContents, LoggedCanFrame, LoggedEvent};
pub use writer::LogWriter;

/// Each message says its reason itself, so none returns it as its `source()` as well:
/// a chain printed with `{:#}` would repeat it ("…: No such file…: No such file…").
/// An MCAP error with the I/O error under it: mcap's own text for an I/O error leaves out
/// which one.
pub fn mcap_reason(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::Io(io) => format!("{e}: {io}"),
        other => other.to_string(),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{}: {cause}", path.display())]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("{}: cannot write the log: {}", path.display(), mcap_reason(cause))]
    Write { path: PathBuf, cause: mcap::McapError },
    #[error("cannot encode a log message as JSON: {0}")]
    Encode(serde_json::Error),
    #[error("{} is not a saac log: {reason}", path.display())]
    NotSaac { path: PathBuf, reason: String },
    /// The file is cut off or corrupt; `offset` is how far reading got.
    #[error(
        "{}: damaged log: {reason} (at byte {offset} of {len}); a tolerant read recovers what precedes it",
        path.display()
    )]
    Damaged {
        path: PathBuf,
        reason: String,
        offset: u64,
        len: u64,
    },
    /// Well-formed MCAP whose saac content is wrong or missing.
    #[error("{}: invalid saac log: {reason}", path.display())]
    Invalid { path: PathBuf, reason: String },
}
