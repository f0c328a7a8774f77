//! Topics, encodings and JSON schemas of a saac log (Foxglove's conventions: schema
//! encoding `jsonschema`, message encoding `json`).

use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};

use saac_core::cycle::{ControllerKind, Faults, Mode, Phase, TaskState};

pub const CYCLE_TOPIC: &str = "/saac/cycle";
pub const EVENT_TOPIC: &str = "/saac/event";
pub const CYCLE_SCHEMA_NAME: &str = "saac.Cycle";
/// CAN frames the console sent and received (only when `can.log_frames` is on).
pub const CAN_TX_TOPIC: &str = "/can/tx";
pub const CAN_RX_TOPIC: &str = "/can/rx";
pub const CAN_SCHEMA_NAME: &str = "saac.CanFrame";

/// One /can/tx or /can/rx message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CanFrameMsg {
    /// Monotonic time since the backend connected, microseconds.
    pub t_us: u64,
    /// 11-bit identifier.
    pub id: u16,
    pub dlc: u8,
    pub data: Vec<u8>,
}

pub const CAN_FRAME_SCHEMA: &str = r#"{
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "title": "saac.CanFrame",
  "description": "One classic CAN frame on the cell's bus (docs/can.md)",
  "type": "object",
  "properties": {
    "t_us": { "type": "integer", "minimum": 0, "description": "Monotonic time since the backend connected, microseconds" },
    "id": { "type": "integer", "minimum": 0, "maximum": 2047, "description": "11-bit CAN identifier" },
    "dlc": { "type": "integer", "minimum": 0, "maximum": 8, "description": "Data length code" },
    "data": { "type": "array", "items": { "type": "integer", "minimum": 0, "maximum": 255 }, "maxItems": 8, "description": "Data bytes" }
  },
  "required": ["t_us", "id", "dlc", "data"],
  "additionalProperties": false
}"#;
pub const LOG_SCHEMA_NAME: &str = "foxglove.Log";
pub const SCHEMA_ENCODING: &str = "jsonschema";
pub const MESSAGE_ENCODING: &str = "json";
/// Version of the message layout; bump it when a field changes meaning or goes away.
pub const SCHEMA_VERSION: &str = "1";
/// Why a log of schema `version` cannot be read, or `None` if it can. Only version 1
/// exists; fields added to it since (`dropped`, `viewer_dropped`) read with defaults, so
/// every schema-1 log reads. A newer version changed a field's meaning or dropped one (that
/// is when it is bumped): reading it as version 1 would show wrong figures, so it is refused.
pub fn version_problem(version: &str) -> Option<String> {
    if version == SCHEMA_VERSION {
        return None;
    }
    Some(match version.trim().parse::<u32>() {
        Ok(v) if v > 1 => format!(
            "written by a newer saac-console (log schema {v}; this one reads schema {SCHEMA_VERSION}): \
             open it with that version or later"
        ),
        Ok(v) => format!(
            "log schema {v} does not exist (the first was {SCHEMA_VERSION}): not a log of this program"
        ),
        Err(_) => format!("unknown log schema {version:?} (this program reads schema {SCHEMA_VERSION})"),
    })
}

/// Channel-metadata key that carries [`SCHEMA_VERSION`].
pub const SCHEMA_VERSION_KEY: &str = "schema_version";
/// The `file` field of every event (foxglove.Log wants a source file; events have none).
pub const EVENT_FILE: &str = "saac";

/// foxglove.Log as Foxglove publishes it for JSON channels.
pub const FOXGLOVE_LOG_SCHEMA: &str = r#"{
  "title": "foxglove.Log",
  "description": "A log message",
  "$comment": "Foxglove's foxglove.Log schema, as written by saac-console",
  "type": "object",
  "properties": {
    "timestamp": {
      "type": "object",
      "title": "time",
      "properties": {
        "sec": { "type": "integer", "minimum": 0 },
        "nsec": { "type": "integer", "minimum": 0, "maximum": 999999999 }
      },
      "description": "Timestamp of log message"
    },
    "level": {
      "title": "foxglove.LogLevel",
      "description": "Log level",
      "oneOf": [
        { "title": "UNKNOWN", "const": 0 },
        { "title": "DEBUG", "const": 1 },
        { "title": "INFO", "const": 2 },
        { "title": "WARNING", "const": 3 },
        { "title": "ERROR", "const": 4 },
        { "title": "FATAL", "const": 5 }
      ]
    },
    "message": { "type": "string", "description": "Log message" },
    "name": { "type": "string", "description": "Process or node name" },
    "file": { "type": "string", "description": "Filename" },
    "line": { "type": "integer", "minimum": 0, "description": "Line number in the file" }
  }
}"#;

/// foxglove.Log's time: seconds and nanoseconds since the Unix epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FoxgloveTime {
    pub sec: u64,
    pub nsec: u32,
}

impl FoxgloveTime {
    pub fn from_epoch_ns(ns: u64) -> Self {
        FoxgloveTime {
            sec: ns / 1_000_000_000,
            // The remainder is below 1e9, so it fits.
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// One /saac/event message.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FoxgloveLog {
    pub timestamp: FoxgloveTime,
    /// 1..5 = DEBUG..FATAL.
    pub level: u8,
    pub message: String,
    pub name: String,
    pub file: String,
    pub line: u32,
}

/// How a `Cycle` field is written.
#[derive(Clone, Copy)]
enum Kind {
    Count,
    /// `json_f64`: a number, or "NaN", "inf", "-inf".
    Real,
    Phase,
    Mode,
    Controller,
    Faults,
    Task,
}

struct Field {
    name: &'static str,
    kind: Kind,
    description: &'static str,
}

const fn field(name: &'static str, kind: Kind, description: &'static str) -> Field {
    Field {
        name,
        kind,
        description,
    }
}

/// Every `Cycle` field; a unit test checks this list against serde's output.
const FIELDS: [Field; 57] = [
    field(
        "n",
        Kind::Count,
        "Period index from the run's start: 0, 1, 2, ...",
    ),
    field(
        "t_s",
        Kind::Real,
        "Control time of this period from the run's start, s",
    ),
    field("f_d_n", Kind::Real, "Desired force after the set-point ramp, N"),
    field(
        "f_e_n",
        Kind::Real,
        "Measured contact force after tare, N (raw sensor value, may be non-finite)",
    ),
    field("f_hat_n", Kind::Real, "Predicted force k_hat (x_hat - x), N"),
    field(
        "e_f_n",
        Kind::Real,
        "Force error f_d - f_e used by the law, N (last good value while feedback is bad)",
    ),
    field(
        "de_f_n_per_s",
        Kind::Real,
        "Filtered derivative of the force error, N/s",
    ),
    field(
        "x_m",
        Kind::Real,
        "Measured tool position, m (raw feedback, may be non-finite)",
    ),
    field(
        "x_c_m",
        Kind::Real,
        "Position command sent to the servo for the next period, after limits, m",
    ),
    field("x_d_m", Kind::Real, "Admittance reference position, m"),
    field("e_m", Kind::Real, "Admittance state e = x_d - x_c, m"),
    field("de_m_per_s", Kind::Real, "Rate of the admittance state, m/s"),
    field("k_hat_n_per_m", Kind::Real, "Environment stiffness estimate, N/m"),
    field("x_hat_m", Kind::Real, "Environment rest-position estimate, m"),
    field("eps_n", Kind::Real, "Prediction error f_hat - f_e, N"),
    field("phase", Kind::Phase, "Contact phase from the phase detector"),
    field("mode", Kind::Mode, "What the command path is doing"),
    field("controller", Kind::Controller, "Force-control law in use"),
    field("faults", Kind::Faults, "Latched fault flags, a bitmask"),
    field(
        "limited",
        Kind::Faults,
        "Limits that acted in this period (not latched), a bitmask",
    ),
    field(
        "period_error_us",
        Kind::Real,
        "Wake-up time minus the period's deadline, microseconds (0 at fast pace)",
    ),
    field(
        "compute_us",
        Kind::Real,
        "Time spent computing this period, microseconds",
    ),
    field(
        "read_us",
        Kind::Real,
        "Of compute_us: reading the backend's feedback, microseconds",
    ),
    field(
        "step_us",
        Kind::Real,
        "Of compute_us: the control law's step (and the task's), microseconds",
    ),
    field(
        "write_us",
        Kind::Real,
        "Of compute_us: writing the command to the backend, microseconds",
    ),
    field(
        "sensor_age_us",
        Kind::Real,
        "Age of the force sample this period used, microseconds (a streaming sensor; else 0)",
    ),
    field(
        "sensor_rate_hz",
        Kind::Real,
        "The streaming force sensor's rate, Hz (else 0)",
    ),
    field(
        "sensor_lost",
        Kind::Count,
        "Force samples lost in the stream since the start (sequence gaps)",
    ),
    field(
        "dropped",
        Kind::Count,
        "Periods the log ring has dropped since the run's start (realtime only)",
    ),
    field(
        "viewer_dropped",
        Kind::Count,
        "Records the viewer rings (the console) have dropped since the run's start",
    ),
    field(
        "lateral_x_m",
        Kind::Real,
        "Lateral set-point of the polishing path, x, m",
    ),
    field(
        "lateral_y_m",
        Kind::Real,
        "Lateral set-point of the polishing path, y, m",
    ),
    field("task", Kind::Task, "Polishing task state"),
    field(
        "pass",
        Kind::Count,
        "Pass of the task, from 1 (0 between passes or without a task)",
    ),
    field("task_done_m", Kind::Real, "Path length done, m"),
    field("task_left_s", Kind::Real, "Time left on the path at the feed, s"),
    field(
        "true_f_n",
        Kind::Real,
        "The simulator's true contact force before the sensor's bias and noise, N (NaN on a real cell)",
    ),
    field(
        "k_p",
        Kind::Real,
        "SAAC's k_p in force (the phase schedule's blend), dimensionless",
    ),
    field("k_d_s", Kind::Real, "SAAC's k_d in force, s"),
    field("b_n_s_per_m", Kind::Real, "Admittance damping b in force, N·s/m"),
    field(
        "transit",
        Kind::Real,
        "A transit's progress on an arm, 0 to 1 (NaN when none is under way)",
    ),
    field(
        "q1_rad",
        Kind::Real,
        "Joint 1 as measured, rad (NaN without joints)",
    ),
    field(
        "q2_rad",
        Kind::Real,
        "Joint 2 as measured, rad (NaN without joints)",
    ),
    field(
        "q3_rad",
        Kind::Real,
        "Joint 3 as measured, rad (NaN without joints)",
    ),
    field(
        "q4_rad",
        Kind::Real,
        "Joint 4 as measured, rad (NaN without joints)",
    ),
    field(
        "q5_rad",
        Kind::Real,
        "Joint 5 as measured, rad (NaN without joints)",
    ),
    field(
        "q6_rad",
        Kind::Real,
        "Joint 6 as measured, rad (NaN without joints)",
    ),
    field("q1_cmd_rad", Kind::Real, "Joint 1's target sent this period, rad"),
    field("q2_cmd_rad", Kind::Real, "Joint 2's target sent this period, rad"),
    field("q3_cmd_rad", Kind::Real, "Joint 3's target sent this period, rad"),
    field("q4_cmd_rad", Kind::Real, "Joint 4's target sent this period, rad"),
    field("q5_cmd_rad", Kind::Real, "Joint 5's target sent this period, rad"),
    field("q6_cmd_rad", Kind::Real, "Joint 6's target sent this period, rad"),
    field(
        "tip_x_m",
        Kind::Real,
        "The tool tip by the FK of the measured joints, lateral x in the work frame, m",
    ),
    field(
        "tip_y_m",
        Kind::Real,
        "The tool tip by the FK of the measured joints, lateral y in the work frame, m",
    ),
    field(
        "tip_z_m",
        Kind::Real,
        "The tool tip by the FK of the measured joints, height along the part's normal, m",
    ),
    field(
        "tilt_rad",
        Kind::Real,
        "The tool axis's angle to the part's normal, by the FK of the measured joints, rad",
    ),
];

pub(crate) fn all_phases() -> [Phase; 3] {
    // Exhaustive on purpose: a new variant stops compiling here until it is listed.
    match Phase::Free {
        Phase::Free | Phase::Contact | Phase::Tracking => {}
    }
    [Phase::Free, Phase::Contact, Phase::Tracking]
}

pub(crate) fn all_modes() -> [Mode; 4] {
    match Mode::Run {
        Mode::Idle | Mode::Run | Mode::Hold | Mode::Retract => {}
    }
    [Mode::Idle, Mode::Run, Mode::Hold, Mode::Retract]
}

pub(crate) fn all_tasks() -> [TaskState; 10] {
    use TaskState::*;
    match None {
        None | Transit | Approach | Running | Paused | Dwell | Lift | Return | Done | Aborted => {}
    }
    [
        None, Transit, Approach, Running, Paused, Dwell, Lift, Return, Done, Aborted,
    ]
}

fn string_enum(names: &[&str], description: &str) -> Value {
    json!({ "type": "string", "enum": names, "description": description })
}

fn bitmask(description: &str) -> Value {
    let bits: Vec<String> = Faults::NAMED
        .iter()
        .map(|(f, name)| format!("bit {} = {name}", f.0.trailing_zeros()))
        .collect();
    json!({
        "type": "integer",
        "minimum": 0,
        "maximum": u32::MAX,
        "description": format!("{description}: {}", bits.join(", ")),
    })
}

fn property(f: &Field) -> Value {
    match f.kind {
        Kind::Count => json!({ "type": "integer", "minimum": 0, "description": f.description }),
        // Same as json_f64::SCHEMA_TYPE (a unit test checks it).
        Kind::Real => json!({
            "type": ["number", "string"],
            "description": format!(
                "{}; NaN and infinities are the strings \"NaN\", \"inf\", \"-inf\"",
                f.description
            ),
        }),
        Kind::Phase => string_enum(&all_phases().map(Phase::name), f.description),
        Kind::Mode => string_enum(&all_modes().map(Mode::name), f.description),
        Kind::Controller => string_enum(&ControllerKind::ALL.map(ControllerKind::name), f.description),
        Kind::Faults => bitmask(f.description),
        Kind::Task => string_enum(&all_tasks().map(TaskState::name), f.description),
    }
}

/// The saac.Cycle JSON schema (draft 2020-12).
pub fn cycle_schema() -> Value {
    let properties: Map<String, Value> = FIELDS.iter().map(|f| (f.name.to_string(), property(f))).collect();
    let required: Vec<&str> = FIELDS.iter().map(|f| f.name).collect();
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": CYCLE_SCHEMA_NAME,
        "description": "Everything about one control period of saac-console (one message per period)",
        "type": "object",
        "properties": properties,
        "required": required,
        "additionalProperties": false,
    })
}

/// The schema text stored in the log.
pub fn cycle_schema_text() -> String {
    format!("{:#}", cycle_schema())
}

#[cfg(test)]
mod tests {
    use super::*;
    use saac_core::cycle::Cycle;
    use saac_core::json_f64;
    use std::collections::BTreeSet;

    fn keys(v: &Value) -> BTreeSet<String> {
        v.as_object()
            .map(|m| m.keys().cloned().collect())
            .unwrap_or_default()
    }

    #[test]
    fn cycle_schema_lists_exactly_the_serialized_fields() {
        let schema = cycle_schema();
        let serialized = serde_json::to_value(Cycle::default()).unwrap();
        assert_eq!(keys(&schema["properties"]), keys(&serialized));
        let required: BTreeSet<String> = schema["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        assert_eq!(required, keys(&serialized));
        assert_eq!(keys(&serialized).len(), 57);
    }

    #[test]
    fn every_property_has_a_type_and_a_description() {
        let schema = cycle_schema();
        for (name, p) in schema["properties"].as_object().unwrap() {
            assert!(p.get("type").is_some(), "{name}");
            assert!(!p["description"].as_str().unwrap().is_empty(), "{name}");
        }
        assert_eq!(schema["title"], "saac.Cycle");
    }

    #[test]
    fn real_fields_use_the_json_f64_type() {
        let expected: Value = serde_json::from_str(json_f64::SCHEMA_TYPE).unwrap();
        assert_eq!(cycle_schema()["properties"]["f_e_n"]["type"], expected);
        assert_eq!(cycle_schema()["properties"]["compute_us"]["type"], expected);
    }

    /// Each serialized value has the JSON type the schema gives it.
    #[test]
    fn serialized_values_match_the_property_types() {
        let schema = cycle_schema();
        let c = Cycle {
            n: 7,
            f_e_n: f64::NAN,
            x_m: f64::NEG_INFINITY,
            faults: Faults(0x1ff),
            ..Cycle::default()
        };
        let v = serde_json::to_value(c).unwrap();
        for (name, value) in v.as_object().unwrap() {
            let p = &schema["properties"][name];
            let ok = match &p["type"] {
                Value::Array(_) => {
                    value.is_number() || ["NaN", "inf", "-inf"].contains(&value.as_str().unwrap_or(""))
                }
                t if t == "integer" => value.is_u64(),
                t if t == "string" => p["enum"].as_array().unwrap().contains(value),
                t => panic!("unexpected type {t} for {name}"),
            };
            assert!(ok, "{name} = {value} does not fit {p}");
        }
    }

    #[test]
    fn enum_names_are_what_serde_writes() {
        for p in all_phases() {
            assert_eq!(serde_json::to_value(p).unwrap(), p.name());
        }
        for m in all_modes() {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
        }
        for c in ControllerKind::ALL {
            assert_eq!(serde_json::to_value(c).unwrap(), c.name());
        }
        let phase = &cycle_schema()["properties"]["phase"]["enum"];
        assert_eq!(phase, &json!(["free", "contact", "tracking"]));
        let mode = &cycle_schema()["properties"]["mode"]["enum"];
        assert_eq!(mode, &json!(["idle", "run", "hold", "retract"]));
    }

    #[test]
    fn fault_bits_are_described() {
        let d = cycle_schema()["properties"]["faults"]["description"]
            .as_str()
            .unwrap()
            .to_string();
        assert!(d.contains("bit 0 = force_limit"), "{d}");
        assert!(d.contains("bit 8 = backend"), "{d}");
        for bit in [
            "bit 9 = node_missing",
            "bit 10 = heartbeat",
            "bit 11 = bad_frame",
            "bit 12 = node_fault",
            "bit 13 = bus",
            "bit 14 = kinematics",
        ] {
            assert!(d.contains(bit), "{d}");
        }
    }

    #[test]
    fn foxglove_log_schema_matches_the_message_type() {
        let schema: Value = serde_json::from_str(FOXGLOVE_LOG_SCHEMA).unwrap();
        assert_eq!(schema["title"], "foxglove.Log");
        let msg = FoxgloveLog {
            timestamp: FoxgloveTime::from_epoch_ns(1_700_000_000_123_456_789),
            level: 2,
            message: "run started".into(),
            name: "run_started".into(),
            file: EVENT_FILE.into(),
            line: 0,
        };
        let v = serde_json::to_value(&msg).unwrap();
        assert_eq!(keys(&schema["properties"]), keys(&v));
        assert_eq!(
            keys(&schema["properties"]["timestamp"]["properties"]),
            keys(&v["timestamp"])
        );
        assert_eq!(
            v["timestamp"],
            json!({ "sec": 1_700_000_000u64, "nsec": 123_456_789 })
        );
    }
}
