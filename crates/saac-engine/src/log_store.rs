//! The MCAP writer as the engine's store.

use crate::engine::sink::{Store, StoreError};
use saac_core::cycle::Cycle;
use saac_core::event::Event;
use saac_log::LogWriter;

impl Store for LogWriter {
    fn cycle(&mut self, c: &Cycle, log_time_ns: u64) -> Result<(), StoreError> {
        self.write_cycle(c, log_time_ns).map_err(StoreError::from)
    }
    fn event(&mut self, e: &Event, log_time_ns: u64) -> Result<(), StoreError> {
        self.write_event(e, log_time_ns).map_err(StoreError::from)
    }
    fn frame(&mut self, f: &crate::backend::LoggedFrame, log_time_ns: u64) -> Result<(), StoreError> {
        self.write_frame(f, log_time_ns).map_err(StoreError::from)
    }
    fn idle(&mut self) -> Result<(), StoreError> {
        self.maybe_flush().map(|_| ()).map_err(StoreError::from)
    }
}

/// An optional log: `None` (`--no-log`) stores nothing.
impl<T: Store> Store for Option<T> {
    fn cycle(&mut self, c: &Cycle, log_time_ns: u64) -> Result<(), StoreError> {
        self.as_mut().map_or(Ok(()), |s| s.cycle(c, log_time_ns))
    }
    fn event(&mut self, e: &Event, log_time_ns: u64) -> Result<(), StoreError> {
        self.as_mut().map_or(Ok(()), |s| s.event(e, log_time_ns))
    }
    fn frame(&mut self, f: &crate::backend::LoggedFrame, log_time_ns: u64) -> Result<(), StoreError> {
        self.as_mut().map_or(Ok(()), |s| s.frame(f, log_time_ns))
    }
    fn idle(&mut self) -> Result<(), StoreError> {
        self.as_mut().map_or(Ok(()), |s| s.idle())
    }
}
