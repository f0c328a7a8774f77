//! Reads a saac log back: strictly (any fault is an error) or tolerantly (everything
//! before the first bad record, e.g. of a run killed mid-chunk).

use std::fs::File;
use std::io::{BufReader, ErrorKind, Read, Seek};
use std::path::Path;

use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::MAGIC;

use super::decode::{Decoder, Stop};
pub use super::decode::{LoggedCanFrame, LoggedEvent};
use super::meta::RunMeta;
use super::LogError;
use saac_core::cycle::Cycle;

/// No record of a saac log comes near this; it bounds what a corrupt length can make the
/// reader allocate.
pub(super) const RECORD_LIMIT_BYTES: usize = 64 * 1024 * 1024;
pub(super) const READ_BUFFER_BYTES: usize = 256 * 1024;

/// No `PartialEq`: cycles hold NaN, so `==` would call equal logs different.
#[derive(Debug, Clone)]
pub struct LogContents {
    /// The run's facts, with the resolved profile and the original profile file; `None`
    /// when the "saac" metadata record is missing (only possible in a tolerant read).
    pub meta: Option<RunMeta>,
    pub cycles: Vec<Cycle>,
    /// One per cycle, ns since the Unix epoch.
    pub cycle_log_times_ns: Vec<u64>,
    pub events: Vec<LoggedEvent>,
    /// `/can/tx` and `/can/rx`, in file order (empty unless the run logged its frames).
    pub can_frames: Vec<LoggedCanFrame>,
    /// The file ends with its summary, footer and end magic, all checked.
    pub complete: bool,
    /// What a tolerant read passed over or where it stopped; `None` for a sound file.
    pub recovered_note: Option<String>,
    /// The report the run wrote at its end, as JSON.
    pub report_json: Option<String>,
}

/// Reads the log at `path`. Never panics on bad input: every fault is an error, or in a
/// tolerant read a note. A file that is not a saac log is an error in both modes.
pub fn read_log(path: &Path, tolerant: bool) -> Result<LogContents, LogError> {
    read_log_with_progress(path, tolerant, &mut |_, _, _| {})
}

/// As `read_log`, calling `progress(bytes_read, file_len, cycles_so_far)` as it goes, so
/// that a viewer can show the start of a long run while the rest is still loading.
pub fn read_log_with_progress(
    path: &Path,
    tolerant: bool,
    progress: &mut dyn FnMut(u64, u64, &[Cycle]),
) -> Result<LogContents, LogError> {
    let io_err = |source| LogError::Io {
        path: path.to_path_buf(),
        cause: source,
    };
    let not_saac = |reason: &str| LogError::NotSaac {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    };
    let mut file = File::open(path).map_err(io_err)?;
    let len = file.metadata().map_err(io_err)?.len();
    if len == 0 {
        return Err(not_saac("the file is empty"));
    }
    let mut magic = [0u8; 8];
    if read_full(&mut file, &mut magic).map_err(io_err)? < MAGIC.len() || magic != MAGIC {
        return Err(not_saac("not an MCAP file (no MCAP magic at its start)"));
    }
    // mcap's reader checks the magic again.
    file.rewind().map_err(io_err)?;
    let mut decoder = Decoder::new(tolerant);
    let mut offset = 0u64;
    let outcome = drive(
        BufReader::with_capacity(READ_BUFFER_BYTES, file),
        &mut decoder,
        &mut offset,
        &mut |offset, d: &Decoder| progress(offset, len, &d.cycles),
    );
    Finish {
        path,
        len,
        offset,
        tolerant,
    }
    .contents(decoder, outcome)
}

/// Feeds the file through mcap's sans-io reader. Chunk CRCs are checked before any of a
/// chunk's records are used, so a damaged chunk yields nothing rather than garbage.
fn drive(
    mut src: impl Read,
    decoder: &mut Decoder,
    offset: &mut u64,
    progress: &mut dyn FnMut(u64, &Decoder),
) -> Result<(), Stop> {
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_prevalidate_chunk_crcs(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true)
            .with_record_length_limit(RECORD_LIMIT_BYTES),
    );
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let got = read_full(&mut src, reader.insert(need)).map_err(Stop::Io)?;
                reader.notify_read(got);
                *offset += got as u64;
                progress(*offset, decoder);
            }
            Ok(LinearReadEvent::Record { opcode, data }) => decoder.record(opcode, data)?,
            Err(e) => return Err(Stop::from_mcap(&e)),
        }
    }
    Ok(())
}

/// Reads until `buf` is full or the file ends; returns the count.
pub(super) fn read_full(src: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match src.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

pub(super) struct Finish<'a> {
    pub path: &'a Path,
    pub len: u64,
    pub offset: u64,
    pub tolerant: bool,
}

impl Finish<'_> {
    pub(super) fn contents(&self, d: Decoder, outcome: Result<(), Stop>) -> Result<LogContents, LogError> {
        let complete = outcome.is_ok();
        let mut notes = Vec::new();
        match outcome {
            Ok(()) => {}
            Err(Stop::Damage { reason, truncated }) if self.tolerant && d.cycle_channel.is_some() => {
                let what = if truncated { "truncated" } else { "damaged" };
                notes.push(format!(
                    "{what} at byte {} of {} ({reason}): recovered {} periods and {} events",
                    self.offset,
                    self.len,
                    d.cycles.len(),
                    d.events.len()
                ));
            }
            Err(Stop::Damage { .. }) if d.cycle_channel.is_none() && d.saw_channels() => {
                return Err(self.error(Stop::NotSaac("no /saac/cycle channel".into())))
            }
            Err(stop) => return Err(self.error(stop)),
        }
        if d.cycle_channel.is_none() {
            return Err(self.error(Stop::NotSaac("no /saac/cycle channel".into())));
        }
        notes.extend(d.problems.iter().cloned());
        if complete {
            for problem in self.check_complete(&d) {
                if !self.tolerant {
                    return Err(self.error(Stop::Invalid(problem)));
                }
                notes.push(problem);
            }
        }
        let meta = d.saac.clone().map(|m| RunMeta {
            profile_resolved_toml: d.profile_toml.clone().unwrap_or_default(),
            task_toml: d.task_toml.clone(),
            profile_text: d
                .profile_file
                .as_ref()
                .map(|(_, t)| t.clone())
                .unwrap_or_default(),
            ..m
        });
        Ok(LogContents {
            meta,
            cycles: d.cycles,
            cycle_log_times_ns: d.cycle_log_times_ns,
            events: d.events,
            can_frames: d.can_frames,
            complete,
            recovered_note: (!notes.is_empty()).then(|| notes.join("; ")),
            report_json: d.report_json,
        })
    }

    /// What a whole file must also have: everything our writer puts in, and message
    /// counts that agree with the summary.
    fn check_complete(&self, d: &Decoder) -> Vec<String> {
        let mut problems = Vec::new();
        let missing = [
            (d.event_channel.is_none(), "no /saac/event channel"),
            (d.saac.is_none(), "no \"saac\" metadata record"),
            (d.profile_toml.is_none(), "no \"profile\" metadata record"),
            (d.profile_file.is_none(), "no profile attachment"),
        ];
        problems.extend(missing.iter().filter(|(m, _)| *m).map(|(_, p)| p.to_string()));
        if let Some(counted) = &d.counted {
            let count = |id: Option<u16>| id.and_then(|id| counted.get(&id).copied()).unwrap_or(0);
            let cycles = count(d.cycle_channel);
            let events = count(d.event_channel);
            let frames: u64 = d.can_channels.iter().map(|id| count(Some(*id))).sum();
            if frames != d.can_frames.len() as u64 {
                problems.push(format!(
                    "the summary counts {frames} CAN frames, the file holds {}",
                    d.can_frames.len()
                ));
            }
            if cycles != d.cycles.len() as u64 || events != d.events.len() as u64 {
                problems.push(format!(
                    "the summary counts {cycles} periods and {events} events, the file holds {} and {}",
                    d.cycles.len(),
                    d.events.len()
                ));
            }
        }
        problems
    }

    fn error(&self, stop: Stop) -> LogError {
        let path = self.path.to_path_buf();
        match stop {
            Stop::Damage { reason, .. } => LogError::Damaged {
                path,
                reason,
                offset: self.offset,
                len: self.len,
            },
            Stop::Invalid(reason) => LogError::Invalid { path, reason },
            Stop::NotSaac(reason) => LogError::NotSaac { path, reason },
            Stop::Io(source) => LogError::Io { path, cause: source },
        }
    }
}
