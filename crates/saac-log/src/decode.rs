//! Turns the records of a saac log, in file order, into cycles, events and run facts.

use std::collections::{BTreeMap, HashMap};

use mcap::records::{op, Record};
use mcap::{parse_record, McapError};

use super::bounds;
use super::meta::{
    RunMeta, PROFILE_MEDIA_TYPE, PROFILE_METADATA, PROFILE_TOML_KEY, REPORT_METADATA, SAAC_METADATA,
    TASK_METADATA,
};
use super::schema::{
    version_problem, CanFrameMsg, FoxgloveLog, CAN_RX_TOPIC, CAN_TX_TOPIC, CYCLE_SCHEMA_NAME, CYCLE_TOPIC,
    EVENT_TOPIC, LOG_SCHEMA_NAME, MESSAGE_ENCODING, SCHEMA_ENCODING, SCHEMA_VERSION_KEY,
};
use saac_core::cycle::Cycle;

/// Why reading stopped. Only `Damage` is recovered from by a tolerant read.
#[derive(Debug)]
pub enum Stop {
    /// The bytes are cut off or corrupt.
    Damage {
        reason: String,
        truncated: bool,
    },
    /// Well-formed, but not what a saac log holds.
    Invalid(String),
    NotSaac(String),
    Io(std::io::Error),
}

impl Stop {
    pub fn damage(reason: impl Into<String>) -> Stop {
        Stop::Damage {
            reason: reason.into(),
            truncated: false,
        }
    }

    pub fn from_mcap(e: &McapError) -> Stop {
        Stop::Damage {
            reason: e.to_string(),
            truncated: matches!(e, McapError::UnexpectedEof),
        }
    }
}

/// An event as read back.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoggedEvent {
    pub log_time_ns: u64,
    /// foxglove.Log level: 1..5 = DEBUG..FATAL.
    pub level: u8,
    pub name: String,
    pub message: String,
}

/// A CAN frame as read back from `/can/tx` or `/can/rx`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoggedCanFrame {
    pub rx: bool,
    pub log_time_ns: u64,
    pub t_us: u64,
    pub id: u16,
    pub data: Vec<u8>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Topic {
    Cycle,
    Event,
    Can { rx: bool },
    Other,
}

#[derive(Default)]
pub struct Decoder {
    tolerant: bool,
    /// Schema id -> (name, encoding).
    schemas: HashMap<u16, (String, String)>,
    channels: HashMap<u16, Topic>,
    pub cycle_channel: Option<u16>,
    pub event_channel: Option<u16>,
    past_data_end: bool,
    pub cycles: Vec<Cycle>,
    pub cycle_log_times_ns: Vec<u64>,
    pub events: Vec<LoggedEvent>,
    pub can_frames: Vec<LoggedCanFrame>,
    /// Ids of the `/can/tx` and `/can/rx` channels.
    pub can_channels: Vec<u16>,
    pub saac: Option<RunMeta>,
    pub profile_toml: Option<String>,
    /// The profile attachment: (name, text).
    pub profile_file: Option<(String, String)>,
    /// The run's report as written at its end (absent in a killed run's log).
    pub report_json: Option<String>,
    pub task_toml: Option<String>,
    /// Per-channel message counts from the summary's statistics.
    pub counted: Option<BTreeMap<u16, u64>>,
    /// Problems a tolerant read passed over.
    pub problems: Vec<String>,
}

impl Decoder {
    pub fn new(tolerant: bool) -> Self {
        Decoder {
            tolerant,
            ..Decoder::default()
        }
    }

    /// A fault confined to one record: a strict read stops, a tolerant one notes it and
    /// goes on (the record's bounds are known, so the next record is intact).
    fn problem(&mut self, stop: Stop) -> Result<(), Stop> {
        if !self.tolerant {
            return Err(stop);
        }
        self.problems.push(match stop {
            Stop::Damage { reason, .. } | Stop::Invalid(reason) | Stop::NotSaac(reason) => reason,
            Stop::Io(e) => e.to_string(),
        });
        Ok(())
    }

    /// A decoder for one chunk of the same file: it knows the file's schemas and channels
    /// (from the summary) and nothing else yet. Strict: a fault sends the whole read back
    /// to the sequential reader, which says where it is.
    pub fn fork(&self) -> Decoder {
        Decoder {
            schemas: self.schemas.clone(),
            channels: self.channels.clone(),
            cycle_channel: self.cycle_channel,
            event_channel: self.event_channel,
            can_channels: self.can_channels.clone(),
            ..Decoder::default()
        }
    }

    /// Takes the periods, events and frames of the chunk `other` decoded, after its own.
    pub fn absorb(&mut self, other: Decoder) {
        self.cycles.extend(other.cycles);
        self.cycle_log_times_ns.extend(other.cycle_log_times_ns);
        self.events.extend(other.events);
        self.can_frames.extend(other.can_frames);
        self.problems.extend(other.problems);
    }

    /// The definitions of `primed` (schemas, channels), for the file-level decoder that
    /// saw only the records outside the chunks.
    pub fn take_definitions(&mut self, primed: &Decoder) {
        self.schemas.clone_from(&primed.schemas);
        self.channels.clone_from(&primed.channels);
        self.cycle_channel = primed.cycle_channel;
        self.event_channel = primed.event_channel;
        self.can_channels.clone_from(&primed.can_channels);
    }

    /// Some channel was defined (a file cut short that has channels but none of ours
    /// is another program's: ours defines /saac/cycle first).
    pub fn saw_channels(&self) -> bool {
        !self.channels.is_empty()
    }

    pub fn record(&mut self, opcode: u8, body: &[u8]) -> Result<(), Stop> {
        if self.past_data_end {
            return self.summary_record(opcode, body);
        }
        match opcode {
            op::MESSAGE => self.message(body),
            op::SCHEMA | op::CHANNEL => self.definition(opcode, body),
            op::METADATA | op::ATTACHMENT => match parse_checked(opcode, body) {
                Ok(record) => self.run_record(record),
                Err(stop) => self.problem(stop),
            },
            op::DATA_END => {
                self.past_data_end = true;
                Ok(())
            }
            op::HEADER | op::MESSAGE_INDEX => Ok(()),
            // Private records are for their writer; anything else here is damage.
            private if private >= 0x80 => Ok(()),
            other => Err(Stop::damage(format!(
                "unexpected record (opcode {other:#04x}) in the data section"
            ))),
        }
    }

    /// After the data end only the statistics matter: the rest repeats or indexes the data.
    fn summary_record(&mut self, opcode: u8, body: &[u8]) -> Result<(), Stop> {
        if opcode != op::STATISTICS {
            return Ok(());
        }
        match parse_record(opcode, body) {
            Ok(Record::Statistics(s)) => {
                self.counted = Some(s.channel_message_counts);
                Ok(())
            }
            Ok(_) => Ok(()),
            Err(e) => self.problem(Stop::from_mcap(&e)),
        }
    }

    fn message(&mut self, body: &[u8]) -> Result<(), Stop> {
        let (header, data) = match parse_record(op::MESSAGE, body) {
            Ok(Record::Message { header, data }) => (header, data),
            Ok(_) => return Err(Stop::damage("a message record did not parse as one")),
            Err(e) => return Err(Stop::from_mcap(&e)),
        };
        match self.channels.get(&header.channel_id) {
            None => Err(Stop::damage(format!(
                "a message on unknown channel {}",
                header.channel_id
            ))),
            Some(Topic::Cycle) => {
                // The hot path: straight into the struct, no intermediate Value.
                let c: Cycle = super::cycle_json::decode(&data).map_err(|e| {
                    Stop::damage(format!(
                        "{CYCLE_TOPIC} message {} does not decode: {e}",
                        self.cycles.len()
                    ))
                })?;
                self.cycles.push(c);
                self.cycle_log_times_ns.push(header.log_time);
                Ok(())
            }
            Some(Topic::Event) => {
                let e: FoxgloveLog = serde_json::from_slice(&data).map_err(|e| {
                    Stop::damage(format!(
                        "{EVENT_TOPIC} message {} does not decode: {e}",
                        self.events.len()
                    ))
                })?;
                self.events.push(LoggedEvent {
                    log_time_ns: header.log_time,
                    level: e.level,
                    name: e.name,
                    message: e.message,
                });
                Ok(())
            }
            Some(Topic::Can { rx }) => {
                let rx = *rx;
                let m: CanFrameMsg = serde_json::from_slice(&data).map_err(|e| {
                    Stop::damage(format!(
                        "CAN frame message {} does not decode: {e}",
                        self.can_frames.len()
                    ))
                })?;
                if m.id > 0x7FF || usize::from(m.dlc) != m.data.len() || m.data.len() > 8 {
                    return self.problem(Stop::Invalid(format!(
                        "CAN frame message {} is no classic CAN frame",
                        self.can_frames.len()
                    )));
                }
                self.can_frames.push(LoggedCanFrame {
                    rx,
                    log_time_ns: header.log_time,
                    t_us: m.t_us,
                    id: m.id,
                    data: m.data,
                });
                Ok(())
            }
            Some(Topic::Other) => Ok(()),
        }
    }

    fn definition(&mut self, opcode: u8, body: &[u8]) -> Result<(), Stop> {
        match parse_checked(opcode, body)? {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, (header.name, header.encoding));
                Ok(())
            }
            Record::Channel(c) => {
                let topic = match c.topic.as_str() {
                    CYCLE_TOPIC => Topic::Cycle,
                    EVENT_TOPIC => Topic::Event,
                    CAN_TX_TOPIC => Topic::Can { rx: false },
                    CAN_RX_TOPIC => Topic::Can { rx: true },
                    _ => Topic::Other,
                };
                if matches!(topic, Topic::Can { .. }) {
                    self.can_channels.push(c.id);
                }
                if matches!(topic, Topic::Cycle | Topic::Event) {
                    self.check_channel(&c, topic)?;
                }
                self.channels.insert(c.id, topic);
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn check_channel(&mut self, c: &mcap::records::Channel, topic: Topic) -> Result<(), Stop> {
        let expected_schema = if topic == Topic::Cycle {
            CYCLE_SCHEMA_NAME
        } else {
            LOG_SCHEMA_NAME
        };
        let schema = self.schemas.get(&c.schema_id);
        let schema_ok =
            schema.is_some_and(|(name, encoding)| name == expected_schema && encoding == SCHEMA_ENCODING);
        if !schema_ok || c.message_encoding != MESSAGE_ENCODING {
            let (name, encoding) = schema.cloned().unwrap_or_default();
            return Err(Stop::NotSaac(format!(
                "channel {} has schema {name:?} ({encoding:?}) and message encoding {:?}, \
                 expected {expected_schema:?} ({SCHEMA_ENCODING:?}) and {MESSAGE_ENCODING:?}",
                c.topic, c.message_encoding
            )));
        }
        if let Some(why) = c
            .metadata
            .get(SCHEMA_VERSION_KEY)
            .and_then(|v| version_problem(v))
        {
            return Err(Stop::Invalid(format!("channel {}: {why}", c.topic)));
        }
        let slot = if topic == Topic::Cycle {
            &mut self.cycle_channel
        } else {
            &mut self.event_channel
        };
        match *slot {
            Some(id) if id != c.id => Err(Stop::Invalid(format!("two {} channels", c.topic))),
            _ => {
                *slot = Some(c.id);
                Ok(())
            }
        }
    }

    fn run_record(&mut self, record: Record) -> Result<(), Stop> {
        match record {
            Record::Metadata(m) if m.name == SAAC_METADATA => match RunMeta::from_saac_record(&m.metadata) {
                Ok((meta, version)) => match version_problem(&version) {
                    Some(why) => Err(Stop::Invalid(why)),
                    None => {
                        self.saac = Some(meta);
                        Ok(())
                    }
                },
                Err(reason) => self.problem(Stop::Invalid(reason)),
            },
            Record::Metadata(m) if m.name == PROFILE_METADATA => match m.metadata.get(PROFILE_TOML_KEY) {
                Some(toml) => {
                    self.profile_toml = Some(toml.clone());
                    Ok(())
                }
                None => self.problem(Stop::Invalid(format!(
                    "\"{PROFILE_METADATA}\" metadata lacks {PROFILE_TOML_KEY}"
                ))),
            },
            Record::Metadata(m) if m.name == TASK_METADATA => {
                self.task_toml = m.metadata.get(PROFILE_TOML_KEY).cloned();
                Ok(())
            }
            Record::Metadata(m) if m.name == REPORT_METADATA => {
                self.report_json = m.metadata.get("json").cloned();
                Ok(())
            }
            Record::Attachment { header, data, .. }
                if header.media_type == PROFILE_MEDIA_TYPE && self.profile_file.is_none() =>
            {
                match String::from_utf8(data.into_owned()) {
                    Ok(text) => {
                        self.profile_file = Some((header.name, text));
                        Ok(())
                    }
                    Err(_) => self.problem(Stop::damage(format!(
                        "the profile attachment {:?} is not UTF-8",
                        header.name
                    ))),
                }
            }
            _ => Ok(()),
        }
    }
}

/// `parse_record` for the records whose inner lengths mcap trusts, checked first.
fn parse_checked(opcode: u8, body: &[u8]) -> Result<Record<'_>, Stop> {
    if !bounds::fits(opcode, body) {
        return Err(Stop::damage(format!(
            "a record (opcode {opcode:#04x}) has lengths that overrun it"
        )));
    }
    parse_record(opcode, body).map_err(|e| Stop::from_mcap(&e))
}
