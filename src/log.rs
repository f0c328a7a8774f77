//! MCAP logs: schemas, writer, reader.
//!
//! One file per run: `/saac/cycle` carries one `Cycle` per control period, `/saac/event`
//! carries events as foxglove.Log, both JSON in zstd chunks, so Foxglove opens the file as is.

mod bounds;
mod decode;
pub mod encode;
pub mod meta;
pub mod reader;
pub mod schema;
pub mod writer;

use std::path::PathBuf;

pub use meta::RunMeta;
pub use reader::{read_log, read_log_with_progress, LogContents, LoggedCanFrame, LoggedEvent};
pub use writer::LogWriter;

#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: cannot write the log: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    #[error("cannot encode a log message as JSON: {0}")]
    Encode(#[source] serde_json::Error),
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
