//! What a log says about its run: the "saac" and "profile" metadata records and the
//! profile attachment.

use std::collections::BTreeMap;

use super::schema::SCHEMA_VERSION;

/// Name of the metadata record describing the run.
pub const SAAC_METADATA: &str = "saac";
/// Name of the metadata record holding the resolved profile.
pub const PROFILE_METADATA: &str = "profile";
/// Key of the resolved profile (TOML text) in the "profile" record.
pub const PROFILE_TOML_KEY: &str = "toml";
/// Name of the metadata record holding the run's report as JSON (key "json").
pub const REPORT_METADATA: &str = "report";
/// Name of the metadata record holding the run's polishing task (key "toml"), if it had one.
pub const TASK_METADATA: &str = "task";
/// Media type of the attached original profile file.
pub const PROFILE_MEDIA_TYPE: &str = "application/toml";

/// Facts about a run, written once at the start of its log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunMeta {
    pub program_version: String,
    pub profile_name: String,
    /// File name of the original profile (the attachment's name).
    pub profile_file_name: String,
    /// The original profile file, as read.
    pub profile_text: String,
    /// The profile after defaults and overrides, as TOML.
    pub profile_resolved_toml: String,
    pub backend: String,
    pub controller: String,
    pub pace: String,
    pub period_s: f64,
    pub start_epoch_ns: u64,
    /// The run's polishing task as TOML (validated), so a review can draw its path.
    pub task_toml: Option<String>,
}

const PROGRAM_VERSION: &str = "program_version";
const PROFILE_NAME: &str = "profile_name";
const PROFILE_FILE: &str = "profile_file";
const BACKEND: &str = "backend";
const CONTROLLER: &str = "controller";
const PACE: &str = "pace";
const PERIOD_S: &str = "period_s";
const START_EPOCH_NS: &str = "start_epoch_ns";
const SCHEMA_VERSION_FIELD: &str = "schema_version";

impl RunMeta {
    /// The "saac" metadata record.
    pub fn saac_record(&self) -> BTreeMap<String, String> {
        // `{}` on f64 prints the shortest text that parses back to the same value.
        [
            (PROGRAM_VERSION, self.program_version.clone()),
            (PROFILE_NAME, self.profile_name.clone()),
            (PROFILE_FILE, self.profile_file_name.clone()),
            (BACKEND, self.backend.clone()),
            (CONTROLLER, self.controller.clone()),
            (PACE, self.pace.clone()),
            (PERIOD_S, self.period_s.to_string()),
            (START_EPOCH_NS, self.start_epoch_ns.to_string()),
            (SCHEMA_VERSION_FIELD, SCHEMA_VERSION.to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }

    /// The "profile" metadata record.
    pub fn profile_record(&self) -> BTreeMap<String, String> {
        BTreeMap::from([(PROFILE_TOML_KEY.to_string(), self.profile_resolved_toml.clone())])
    }

    /// The "task" metadata record, for a run with a task.
    pub fn task_record(&self) -> Option<BTreeMap<String, String>> {
        let t = self.task_toml.as_ref()?;
        Some(BTreeMap::from([(PROFILE_TOML_KEY.to_string(), t.clone())]))
    }

    /// Parses a "saac" record into the run facts and the schema version it names. The
    /// profile texts are left empty: they come from the other records.
    pub fn from_saac_record(m: &BTreeMap<String, String>) -> Result<(RunMeta, String), String> {
        let text = |k: &str| {
            m.get(k)
                .cloned()
                .ok_or_else(|| format!("\"saac\" metadata lacks {k}"))
        };
        let period = text(PERIOD_S)?;
        let start = text(START_EPOCH_NS)?;
        let meta = RunMeta {
            program_version: text(PROGRAM_VERSION)?,
            profile_name: text(PROFILE_NAME)?,
            profile_file_name: text(PROFILE_FILE)?,
            backend: text(BACKEND)?,
            controller: text(CONTROLLER)?,
            pace: text(PACE)?,
            period_s: period
                .parse()
                .map_err(|_| format!("\"saac\" metadata: period_s {period:?} is not a number"))?,
            start_epoch_ns: start
                .parse()
                .map_err(|_| format!("\"saac\" metadata: start_epoch_ns {start:?} is not an integer"))?,
            ..RunMeta::default()
        };
        Ok((meta, text(SCHEMA_VERSION_FIELD)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saac_record_round_trips() {
        let meta = RunMeta {
            program_version: "0.1.0".into(),
            profile_name: "flat".into(),
            profile_file_name: "flat.toml".into(),
            backend: "sim".into(),
            controller: "saac".into(),
            pace: "realtime".into(),
            period_s: 0.005,
            start_epoch_ns: 1_700_000_000_000_000_001,
            ..RunMeta::default()
        };
        let rec = meta.saac_record();
        assert_eq!(rec["period_s"], "0.005");
        assert_eq!(rec["schema_version"], "1");
        let (back, version) = RunMeta::from_saac_record(&rec).unwrap();
        assert_eq!(back, meta);
        assert_eq!(version, "1");
    }

    #[test]
    fn bad_records_are_refused_with_the_key() {
        let mut rec = RunMeta::default().saac_record();
        rec.insert("period_s".into(), "fast".into());
        assert!(RunMeta::from_saac_record(&rec).unwrap_err().contains("period_s"));
        rec.remove("backend");
        assert!(RunMeta::from_saac_record(&rec).unwrap_err().contains("backend"));
    }
}
