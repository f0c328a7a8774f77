//! TEMP STUB
use crate::cycle::Cycle;
use crate::event::Event;
use std::path::{Path, PathBuf};
#[derive(Debug, thiserror::Error)]
#[error("log")]
pub struct LogError;
pub struct RunMeta {
    pub program_version: String,
    pub profile_name: String,
    pub profile_file_name: String,
    pub profile_text: String,
    pub profile_resolved_toml: String,
    pub backend: String,
    pub controller: String,
    pub pace: String,
    pub period_s: f64,
    pub start_epoch_ns: u64,
}
pub struct LogWriter;
impl LogWriter {
    pub fn create(_path: &Path, _meta: &RunMeta) -> Result<Self, LogError> {
        Ok(LogWriter)
    }
    pub fn write_cycle(&mut self, _c: &Cycle, _t: u64) -> Result<(), LogError> {
        Ok(())
    }
    pub fn write_event(&mut self, _e: &Event, _t: u64) -> Result<(), LogError> {
        Ok(())
    }
    pub fn maybe_flush(&mut self) -> Result<(), LogError> {
        Ok(())
    }
    pub fn finish(self) -> Result<PathBuf, LogError> {
        Ok(PathBuf::new())
    }
}
pub struct LoggedEvent {
    pub name: String,
    pub message: String,
}
pub struct LogContents {
    pub meta: Option<RunMeta>,
    pub cycles: Vec<Cycle>,
    pub recovered_note: Option<String>,
    pub events: Vec<LoggedEvent>,
}
pub fn read_log(_p: &Path, _t: bool) -> Result<LogContents, LogError> {
    Err(LogError)
}
