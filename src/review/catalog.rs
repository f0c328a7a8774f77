//! The log browser's list: one entry per file in a folder, read from the file's summary
//! and metadata only (no periods), so that a folder of hour-long runs lists at once.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::log::meta::RunMeta;
use crate::report::Report;

/// How far a file can be trusted before it is opened.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Status {
    /// Summary, footer and the run's report are there.
    Complete,
    /// No summary (a killed run): opening it recovers what it holds.
    Incomplete,
    /// Not a saac log, or unreadable: the reason.
    Unreadable(String),
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Entry {
    pub path: PathBuf,
    pub file_bytes: u64,
    pub status: Status,
    pub start_epoch_ns: Option<u64>,
    pub profile: Option<String>,
    pub backend: Option<String>,
    pub duration_s: Option<f64>,
    /// Every controller the run used, in order.
    pub controllers: Vec<String>,
    pub faults: Vec<String>,
    pub t_contact_s: Option<f64>,
    pub t_settle_s: Option<f64>,
    pub mse_n2: Option<f64>,
    pub max_abs_error_n: Option<f64>,
}

impl Entry {
    fn blank(path: &Path, file_bytes: u64, status: Status) -> Entry {
        Entry {
            path: path.to_path_buf(),
            file_bytes,
            status,
            start_epoch_ns: None,
            profile: None,
            backend: None,
            duration_s: None,
            controllers: Vec::new(),
            faults: Vec::new(),
            t_contact_s: None,
            t_settle_s: None,
            mse_n2: None,
            max_abs_error_n: None,
        }
    }

    /// `<UTC>-<profile>-<controller>[-<n>].mcap`, the default name: what it says when the
    /// file itself cannot (a killed run has no summary).
    fn fill_from_name(&mut self) {
        let Some(stem) = self.path.file_stem().and_then(|s| s.to_str()) else {
            return;
        };
        let Some((_, rest)) = stem.split_once('-') else {
            return;
        };
        // The number of a run that started in the same second as another of its name.
        let rest = match rest.rsplit_once('-') {
            Some((head, n)) if !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()) => head,
            _ => rest,
        };
        if let Some((profile, controller)) = rest.rsplit_once('-') {
            self.profile.get_or_insert_with(|| profile.to_string());
            if self.controllers.is_empty() {
                self.controllers.push(controller.to_string());
            }
        }
    }
}

/// What the summary of a complete file holds for the list.
fn from_summary(bytes: &[u8], e: &mut Entry) -> Result<bool, String> {
    let summary = match mcap::Summary::read(bytes) {
        Ok(Some(s)) => s,
        // No summary, or none that reads (no end magic: a killed run): opening the file
        // recovers what it holds.
        Ok(None) | Err(_) => return Ok(false),
    };
    if !summary
        .channels
        .values()
        .any(|c| c.topic == crate::log::schema::CYCLE_TOPIC)
    {
        return Err("not a saac log: no /saac/cycle channel".into());
    }
    let mut report = None;
    for idx in &summary.metadata_indexes {
        let Ok(m) = mcap::read::metadata(bytes, idx) else {
            continue;
        };
        match m.name.as_str() {
            crate::log::meta::SAAC_METADATA => {
                if let Ok((meta, version)) = RunMeta::from_saac_record(&m.metadata) {
                    if let Some(why) = crate::log::schema::version_problem(&version) {
                        return Err(why);
                    }
                    e.start_epoch_ns = Some(meta.start_epoch_ns);
                    e.profile = Some(meta.profile_name);
                    e.backend = Some(meta.backend);
                    e.controllers = vec![meta.controller];
                }
            }
            crate::log::meta::REPORT_METADATA => {
                report = m
                    .metadata
                    .get("json")
                    .and_then(|j| serde_json::from_str::<Report>(j).ok());
            }
            _ => {}
        }
    }
    if let Some(r) = report {
        let m = r.metrics;
        e.duration_s = Some(m.duration_s);
        e.controllers = std::iter::once(m.controller.to_string())
            .chain(m.switches.iter().map(|s| s.to.to_string()))
            .collect();
        e.faults = m.faults.into_iter().map(|f| f.fault).collect();
        e.t_contact_s = m.t_contact_s;
        e.t_settle_s = m.t_settle_s;
        e.mse_n2 = m.mse_n2;
        e.max_abs_error_n = m.max_abs_error_n;
        // A console run has no window from t = 0 (it waited for Start): its longest
        // segment stands for it, with figures from that segment's start.
        let longest = r
            .segments
            .iter()
            .max_by(|a, b| (a.t1_s - a.t0_s).total_cmp(&(b.t1_s - b.t0_s)));
        if let Some(g) = longest.filter(|_| m.waited_for_start && !m.window_on_path) {
            e.t_contact_s = g.t_contact_s;
            e.t_settle_s = g.t_settle_s;
            e.mse_n2 = g.mse_n2;
            e.max_abs_error_n = g.max_abs_error_n;
        }
    } else if let Some(st) = summary.stats {
        e.duration_s = Some(st.message_end_time.saturating_sub(st.message_start_time) as f64 / 1e9);
    }
    Ok(true)
}

/// One file's entry. Never panics: the mcap crate's summary parser is guarded, since a
/// damaged file can make it index out of bounds.
pub fn entry(path: &Path) -> Entry {
    let file_bytes = std::fs::metadata(path).map_or(0, |m| m.len());
    if path.is_dir() {
        return Entry::blank(path, 0, Status::Unreadable("a folder, not a log file".into()));
    }
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(err) => return Entry::blank(path, file_bytes, Status::Unreadable(err.to_string())),
    };
    if file_bytes < 8 {
        return Entry::blank(
            path,
            file_bytes,
            Status::Unreadable("empty or too short for MCAP".into()),
        );
    }
    // SAFETY: read-only map of a file we do not modify; a writer still appending to it
    // only adds bytes past what we read.
    let map = match unsafe { memmap2::Mmap::map(&file) } {
        Ok(m) => m,
        Err(err) => return Entry::blank(path, file_bytes, Status::Unreadable(err.to_string())),
    };
    if map[..8] != mcap::MAGIC[..] {
        return Entry::blank(path, file_bytes, Status::Unreadable("not an MCAP file".into()));
    }
    let mut e = Entry::blank(path, file_bytes, Status::Incomplete);
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| from_summary(&map, &mut e))) {
        Ok(Ok(true)) => e.status = Status::Complete,
        Ok(Ok(false)) => e.fill_from_name(),
        Ok(Err(reason)) => e.status = Status::Unreadable(reason),
        Err(_) => {
            e.status = Status::Incomplete;
            e.fill_from_name();
        }
    }
    e
}

/// Every `.mcap` in `dir`, newest first.
pub fn scan(dir: &Path) -> std::io::Result<Vec<Entry>> {
    let mut out = Vec::new();
    for item in std::fs::read_dir(dir)? {
        let path = item?.path();
        if path.extension().is_some_and(|x| x == "mcap") && path.is_file() {
            out.push(entry(&path));
        }
    }
    sort(&mut out, SortKey::Start, true);
    Ok(out)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SortKey {
    Start,
    Profile,
    Duration,
    Mse,
    Faults,
}

impl SortKey {
    pub const ALL: [SortKey; 5] = [
        SortKey::Start,
        SortKey::Profile,
        SortKey::Duration,
        SortKey::Mse,
        SortKey::Faults,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SortKey::Start => "start",
            SortKey::Profile => "profile",
            SortKey::Duration => "duration",
            SortKey::Mse => "MSE",
            SortKey::Faults => "faults",
        }
    }
}

/// Sort in place; entries without the key go last either way.
pub fn sort(entries: &mut [Entry], key: SortKey, descending: bool) {
    let num = |e: &Entry| -> Option<f64> {
        match key {
            SortKey::Start => e.start_epoch_ns.map(|t| t as f64),
            SortKey::Duration => e.duration_s,
            SortKey::Mse => e.mse_n2,
            SortKey::Faults => Some(e.faults.len() as f64),
            SortKey::Profile => None,
        }
    };
    entries.sort_by(|a, b| {
        let ord = if key == SortKey::Profile {
            a.profile.cmp(&b.profile)
        } else {
            match (num(a), num(b)) {
                (Some(x), Some(y)) => x.total_cmp(&y),
                (Some(_), None) => return std::cmp::Ordering::Less,
                (None, Some(_)) => return std::cmp::Ordering::Greater,
                // By file name, whichever the direction.
                (None, None) => return a.path.cmp(&b.path),
            }
        };
        if descending {
            ord.reverse()
        } else {
            ord
        }
    });
}
