//! Writes one run's MCAP log: the run's metadata first, then cycles and events.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, McapError, WriteOptions, Writer};

use super::encode::{self, CycleEncoder};
use super::meta::{
    RunMeta, PROFILE_MEDIA_TYPE, PROFILE_METADATA, REPORT_METADATA, SAAC_METADATA, TASK_METADATA,
};
use super::schema::{
    cycle_schema_text, CAN_FRAME_SCHEMA, CAN_RX_TOPIC, CAN_SCHEMA_NAME, CAN_TX_TOPIC, CYCLE_SCHEMA_NAME,
    CYCLE_TOPIC, EVENT_TOPIC, FOXGLOVE_LOG_SCHEMA, LOG_SCHEMA_NAME, MESSAGE_ENCODING, SCHEMA_ENCODING,
    SCHEMA_VERSION, SCHEMA_VERSION_KEY,
};
use super::LogError;
use saac_core::cycle::Cycle;
use saac_core::event::Event;

/// A killed run loses at most the chunk since the last flush.
pub const FLUSH_INTERVAL: Duration = Duration::from_secs(1);
/// Target uncompressed chunk size. At real-time pace the flush closes chunks first (a
/// second is about 200 periods); at fast pace this keeps them bounded.
pub const CHUNK_SIZE_BYTES: u64 = 512 * 1024;
const BUFFER_BYTES: usize = 64 * 1024;
/// zstd level 1 (strategy "fast"): mcap's default, 3, spends most of the log's CPU in
/// zstd's doubleFast search, for a file only slightly smaller. Any zstd reader reads it.
pub const ZSTD_LEVEL: u32 = 1;

fn io_error(path: &Path, source: std::io::Error) -> LogError {
    LogError::Io {
        path: path.to_path_buf(),
        cause: source,
    }
}

pub struct LogWriter {
    mcap: Writer<BufWriter<File>>,
    path: PathBuf,
    cycle_channel: u16,
    event_channel: u16,
    cycle_sequence: u32,
    event_sequence: u32,
    /// `/can/tx` and `/can/rx`, once `add_can_channels` made them.
    can_channels: Option<[u16; 2]>,
    can_sequence: [u32; 2],
    /// Reused so that a period's JSON costs no allocation.
    json: Vec<u8>,
    cycles: CycleEncoder,
    last_flush: Instant,
    bytes_on_disk: u64,
}

impl LogWriter {
    /// Creates the file (never over an existing one) and its parent directories, and
    /// writes the schemas, channels, metadata and the profile attachment.
    pub fn create(path: &Path, meta: &RunMeta) -> Result<Self, LogError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
        }
        let file = File::options()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|e| io_error(path, e))?;
        let mcap_err = |source| LogError::Write {
            path: path.to_path_buf(),
            cause: source,
        };
        let mcap = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .chunk_size(Some(CHUNK_SIZE_BYTES))
            // Compress on the writer's own thread: no worker threads competing with control.
            .compression_threads(0)
            .library(format!("saac-console/{}", meta.program_version))
            .create(BufWriter::with_capacity(BUFFER_BYTES, file))
            .map_err(mcap_err)?;
        let mut w = LogWriter {
            mcap,
            path: path.to_path_buf(),
            cycle_channel: 0,
            event_channel: 0,
            cycle_sequence: 0,
            event_sequence: 0,
            can_channels: None,
            can_sequence: [0; 2],
            json: Vec::with_capacity(1024),
            cycles: CycleEncoder::new(),
            last_flush: Instant::now(),
            bytes_on_disk: 0,
        };
        w.write_preamble(meta).map_err(mcap_err)?;
        w.flush()?;
        Ok(w)
    }

    fn write_preamble(&mut self, meta: &RunMeta) -> Result<(), McapError> {
        let channel_meta = BTreeMap::from([(SCHEMA_VERSION_KEY.to_string(), SCHEMA_VERSION.to_string())]);
        let cycle_schema =
            self.mcap
                .add_schema(CYCLE_SCHEMA_NAME, SCHEMA_ENCODING, cycle_schema_text().as_bytes())?;
        self.cycle_channel =
            self.mcap
                .add_channel(cycle_schema, CYCLE_TOPIC, MESSAGE_ENCODING, &channel_meta)?;
        let log_schema =
            self.mcap
                .add_schema(LOG_SCHEMA_NAME, SCHEMA_ENCODING, FOXGLOVE_LOG_SCHEMA.as_bytes())?;
        self.event_channel =
            self.mcap
                .add_channel(log_schema, EVENT_TOPIC, MESSAGE_ENCODING, &channel_meta)?;
        self.mcap.write_metadata(&Metadata {
            name: SAAC_METADATA.to_string(),
            metadata: meta.saac_record(),
        })?;
        self.mcap.write_metadata(&Metadata {
            name: PROFILE_METADATA.to_string(),
            metadata: meta.profile_record(),
        })?;
        if let Some(task) = meta.task_record() {
            self.mcap.write_metadata(&Metadata {
                name: TASK_METADATA.to_string(),
                metadata: task,
            })?;
        }
        self.mcap.attach(&Attachment {
            log_time: meta.start_epoch_ns,
            create_time: meta.start_epoch_ns,
            name: meta.profile_file_name.clone(),
            media_type: PROFILE_MEDIA_TYPE.to_string(),
            data: Cow::Borrowed(meta.profile_text.as_bytes()),
        })
    }

    /// Adds `/can/tx` and `/can/rx` (a run whose profile logs its frames).
    pub fn add_can_channels(&mut self) -> Result<(), LogError> {
        if self.can_channels.is_some() {
            return Ok(());
        }
        let meta = BTreeMap::from([(SCHEMA_VERSION_KEY.to_string(), SCHEMA_VERSION.to_string())]);
        let mcap_err = |source| LogError::Write {
            path: self.path.clone(),
            cause: source,
        };
        let schema = self
            .mcap
            .add_schema(CAN_SCHEMA_NAME, SCHEMA_ENCODING, CAN_FRAME_SCHEMA.as_bytes())
            .map_err(mcap_err)?;
        let tx = self
            .mcap
            .add_channel(schema, CAN_TX_TOPIC, MESSAGE_ENCODING, &meta)
            .map_err(mcap_err)?;
        let rx = self
            .mcap
            .add_channel(schema, CAN_RX_TOPIC, MESSAGE_ENCODING, &meta)
            .map_err(mcap_err)?;
        self.can_channels = Some([tx, rx]);
        Ok(())
    }

    /// One CAN frame, on `/can/rx` or `/can/tx`; ignored without `add_can_channels`.
    pub fn write_frame(
        &mut self,
        f: &saac_core::can_frame::LoggedFrame,
        log_time_ns: u64,
    ) -> Result<(), LogError> {
        let Some(channels) = self.can_channels else {
            return Ok(());
        };
        let k = usize::from(f.rx);
        self.json.clear();
        encode::frame_json(f, &mut self.json).map_err(LogError::Encode)?;
        let header = MessageHeader {
            channel_id: channels[k],
            sequence: self.can_sequence[k],
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.can_sequence[k] = self.can_sequence[k].wrapping_add(1);
        self.write_json(&header)
    }

    /// One period; `log_time_ns` is ns since the Unix epoch.
    pub fn write_cycle(&mut self, c: &Cycle, log_time_ns: u64) -> Result<(), LogError> {
        self.json.clear();
        self.cycles.encode(c, &mut self.json);
        let header = MessageHeader {
            channel_id: self.cycle_channel,
            sequence: self.cycle_sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.cycle_sequence = self.cycle_sequence.wrapping_add(1);
        self.write_json(&header)
    }

    /// One event as foxglove.Log; `log_time_ns` is ns since the Unix epoch.
    pub fn write_event(&mut self, e: &Event, log_time_ns: u64) -> Result<(), LogError> {
        self.write_message(e.level(), e.name(), e.message(), log_time_ns)
    }

    /// A line of the program's own on `/saac/event` (a failed connection, before any
    /// period): the same foxglove.Log record as an event.
    pub fn write_message(
        &mut self,
        level: saac_core::event::Level,
        name: &str,
        message: String,
        log_time_ns: u64,
    ) -> Result<(), LogError> {
        self.json.clear();
        encode::message_json(level, name, message, log_time_ns, &mut self.json).map_err(LogError::Encode)?;
        let header = MessageHeader {
            channel_id: self.event_channel,
            sequence: self.event_sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        self.event_sequence = self.event_sequence.wrapping_add(1);
        self.write_json(&header)
    }

    fn write_json(&mut self, header: &MessageHeader) -> Result<(), LogError> {
        self.mcap
            .write_to_known_channel(header, &self.json)
            .map_err(|source| LogError::Write {
                path: self.path.clone(),
                cause: source,
            })
    }

    /// Flushes if a second or more has passed since the last flush; says whether it did.
    /// Cheap otherwise: call it after every batch, and on a timer when no cycles come.
    pub fn maybe_flush(&mut self) -> Result<bool, LogError> {
        self.maybe_flush_at(Instant::now())
    }

    /// [`Self::maybe_flush`] with the clock given, for tests.
    pub fn maybe_flush_at(&mut self, now: Instant) -> Result<bool, LogError> {
        if now.saturating_duration_since(self.last_flush) < FLUSH_INTERVAL {
            return Ok(false);
        }
        self.flush_at(now)?;
        Ok(true)
    }

    /// Closes the current chunk and hands everything to the OS, so a reader (or a
    /// recovery after a kill) sees every message written so far.
    pub fn flush(&mut self) -> Result<(), LogError> {
        self.flush_at(Instant::now())
    }

    fn flush_at(&mut self, now: Instant) -> Result<(), LogError> {
        self.mcap.flush().map_err(|source| LogError::Write {
            path: self.path.clone(),
            cause: source,
        })?;
        self.last_flush = now;
        // Once a second is cheap enough for a stat, and exact right after a flush.
        if let Ok(m) = fs::metadata(&self.path) {
            self.bytes_on_disk = m.len();
        }
        Ok(())
    }

    /// Size of the file as of the last flush.
    pub fn bytes_written(&self) -> u64 {
        self.bytes_on_disk
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the summary and indexes, syncs the file and returns its path.
    /// Store the run's report (JSON) as the metadata record "report", so that a log browser
    /// can list a run's headline figures from the summary without reading its periods.
    pub fn write_report(&mut self, report_json: &str) -> Result<(), LogError> {
        let mut metadata = std::collections::BTreeMap::new();
        metadata.insert("json".to_string(), report_json.to_string());
        let path = self.path.clone();
        self.mcap
            .write_metadata(&Metadata {
                name: REPORT_METADATA.to_string(),
                metadata,
            })
            .map_err(|source| LogError::Write { path, cause: source })
    }

    pub fn finish(mut self) -> Result<PathBuf, LogError> {
        let path = self.path.clone();
        self.mcap.finish().map_err(|source| LogError::Write {
            path: path.clone(),
            cause: source,
        })?;
        let file = self
            .mcap
            .into_inner()
            .into_inner()
            .map_err(|e| io_error(&path, e.into_error()))?;
        file.sync_all().map_err(|e| io_error(&path, e))?;
        Ok(path)
    }
}
