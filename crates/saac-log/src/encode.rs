//! The JSON of every log message, one function each (the log writer and the live view
//! both call them, so a live message is byte for byte the log's).
//!
//! The `/saac/cycle` JSON of one period, written by hand: byte for byte what
//! `serde_json::to_writer(&cycle)` writes (tests check it), at a fraction of the cost.
//!
//! serde_json formats floats with `zmij` and integers with `itoa`, so using them directly
//! gives the same text. What serde adds on top (a `Serializer` call per field, `fmt`
//! machinery for the enum names) is what this saves, and a field that did not change
//! since the last period reuses its text instead of being formatted again.

use super::schema::{CanFrameMsg, FoxgloveLog, FoxgloveTime, EVENT_FILE};
use saac_core::can_frame::LoggedFrame;
use saac_core::cycle::{ControllerKind, Cycle, Faults, Mode, Phase, TaskState};
use saac_core::event::{Event, Level};

/// The `/saac/event` JSON (foxglove.Log) of one line at `log_time_ns` (ns since the Unix
/// epoch): what the log writes for an event, and the live view sends.
pub fn message_json(
    level: Level,
    name: &str,
    message: String,
    log_time_ns: u64,
    out: &mut Vec<u8>,
) -> Result<(), serde_json::Error> {
    let msg = FoxgloveLog {
        timestamp: FoxgloveTime::from_epoch_ns(log_time_ns),
        level: level as u8,
        message,
        name: name.to_string(),
        file: EVENT_FILE.to_string(),
        line: 0,
    };
    serde_json::to_writer(out, &msg)
}

/// [`message_json`] of an event.
pub fn event_json(e: &Event, log_time_ns: u64, out: &mut Vec<u8>) -> Result<(), serde_json::Error> {
    message_json(e.level(), e.name(), e.message(), log_time_ns, out)
}

/// The `/can/tx` or `/can/rx` JSON of one frame (which one: `f.rx`).
pub fn frame_json(f: &LoggedFrame, out: &mut Vec<u8>) -> Result<(), serde_json::Error> {
    let msg = CanFrameMsg {
        t_us: f.t_us,
        id: f.frame.id(),
        dlc: f.frame.dlc() as u8,
        data: f.frame.data().to_vec(),
    };
    serde_json::to_writer(out, &msg)
}

/// Room for one value's text: zmij's buffer (24 bytes) holds the longest `f64`; a `u64`
/// takes 20, `"-inf"` 6, the longest name with its quotes 10.
const TEXT_MAX: usize = 24;

/// The last text of one field, reused while the field's value (`code`) stays the same.
#[derive(Clone, Copy)]
struct Text {
    code: u64,
    len: u8,
    bytes: [u8; TEXT_MAX],
}

impl Text {
    fn new(code: u64, write: impl FnOnce(&mut Text)) -> Text {
        let mut t = Text {
            code,
            len: 0,
            bytes: [0; TEXT_MAX],
        };
        write(&mut t);
        t
    }

    fn set(&mut self, s: &[u8]) {
        // Every value fits (see TEXT_MAX); a longer one would show in the tests as a
        // difference from serde_json, not as a panic on the log thread.
        let n = s.len().min(TEXT_MAX);
        self.bytes[..n].copy_from_slice(&s[..n]);
        self.len = n as u8;
    }
}

fn write_real(v: f64, t: &mut Text) {
    let mut buf = zmij::Buffer::new();
    // The strings of `json_f64`: serde_json would write `null` and lose the value.
    let s: &str = if v.is_finite() {
        buf.format_finite(v)
    } else if v.is_nan() {
        "\"NaN\""
    } else if v > 0.0 {
        "\"inf\""
    } else {
        "\"-inf\""
    };
    t.set(s.as_bytes());
}

/// The names serde writes for the string fields (`rename_all = "lowercase"`).
pub trait LogName: Copy {
    fn log_name(self) -> &'static str;
    /// Tells variants apart, for the cache.
    fn code(self) -> u64;
}

macro_rules! log_names {
    ($($t:ty),*) => {$(
        impl LogName for $t {
            fn log_name(self) -> &'static str {
                self.name()
            }
            fn code(self) -> u64 {
                self as u64
            }
        }
    )*};
}

log_names!(Phase, Mode, ControllerKind, TaskState);

/// Writes one field at a time; `key` already holds the separator, quotes and colon.
struct Fields<'a> {
    out: &'a mut Vec<u8>,
    cache: &'a mut Vec<Text>,
    /// The next field's place in the field order, its slot in `cache`.
    next: usize,
}

impl Fields<'_> {
    // Inlined so that the key's length is a constant and its copy a few moves, not a
    // call to memcpy (some 30 a period).
    #[inline(always)]
    fn field(&mut self, key: &'static str, code: u64, write: impl FnOnce(&mut Text)) {
        self.out.extend_from_slice(key.as_bytes());
        let t = match self.cache.get_mut(self.next) {
            Some(t) => {
                if t.code != code {
                    t.code = code;
                    write(t);
                }
                *t
            }
            // First period: the cache grows to the number of fields, once.
            None => {
                let t = Text::new(code, write);
                self.cache.push(t);
                t
            }
        };
        self.next += 1;
        // A fixed-size copy and a cut, cheaper than a copy of the exact length.
        let start = self.out.len();
        self.out.extend_from_slice(&t.bytes);
        self.out.truncate(start + usize::from(t.len));
    }

    #[inline(always)]
    fn real(&mut self, key: &'static str, v: f64) {
        self.field(key, v.to_bits(), |t| write_real(v, t));
    }

    #[inline(always)]
    fn count(&mut self, key: &'static str, v: impl Into<u64>) {
        let v = v.into();
        self.field(key, v, |t| t.set(itoa::Buffer::new().format(v).as_bytes()));
    }

    #[inline(always)]
    fn bits(&mut self, key: &'static str, v: Faults) {
        self.count(key, v.0);
    }

    #[inline(always)]
    fn name(&mut self, key: &'static str, v: impl LogName) {
        // Names are lowercase ASCII letters and `_`: nothing to escape.
        self.field(key, v.code(), |t| {
            let mut q = [b'"'; TEXT_MAX];
            let name = v.log_name().as_bytes();
            let n = name.len().min(TEXT_MAX - 2);
            q[1..=n].copy_from_slice(&name[..n]);
            t.set(&q[..n + 2]);
        });
    }
}

/// Every field of `Cycle` in its declaration order (serde's, the log's), with how its text
/// is written: the one list `CycleEncoder` writes by and `cycle_json` reads by. Calls
/// `$m!(ARGS; name: how, …)`.
macro_rules! with_cycle_fields {
    ($m:ident!($($args:tt)*)) => {
        $m!($($args)*;
            n: count,
            t_s: real,
            f_d_n: real,
            f_e_n: real,
            f_hat_n: real,
            e_f_n: real,
            de_f_n_per_s: real,
            x_m: real,
            x_c_m: real,
            x_d_m: real,
            e_m: real,
            de_m_per_s: real,
            k_hat_n_per_m: real,
            x_hat_m: real,
            eps_n: real,
            phase: name,
            mode: name,
            controller: name,
            faults: bits,
            limited: bits,
            period_error_us: real,
            compute_us: real,
            read_us: real,
            step_us: real,
            write_us: real,
            sensor_age_us: real,
            sensor_rate_hz: real,
            sensor_lost: count,
            dropped: count,
            viewer_dropped: count,
            lateral_x_m: real,
            lateral_y_m: real,
            task: name,
            pass: count,
            task_done_m: real,
            task_left_s: real,
            true_f_n: real,
            k_p: real,
            k_d_s: real,
            b_n_s_per_m: real,
            transit: real,
            q1_rad: real,
            q2_rad: real,
            q3_rad: real,
            q4_rad: real,
            q5_rad: real,
            q6_rad: real,
            q1_cmd_rad: real,
            q2_cmd_rad: real,
            q3_cmd_rad: real,
            q4_cmd_rad: real,
            q5_cmd_rad: real,
            q6_cmd_rad: real,
            tip_x_m: real,
            tip_y_m: real,
            tip_z_m: real,
            tilt_rad: real,
        )
    };
}
pub(crate) use with_cycle_fields;

/// Writes the fields `with_cycle_fields` lists.
macro_rules! cycle_fields {
    ($c:expr, $f:expr; $first:ident: $first_how:ident, $($name:ident: $how:ident,)*) => {{
        $f.$first_how(concat!("{\"", stringify!($first), "\":"), $c.$first);
        $($f.$how(concat!(",\"", stringify!($name), "\":"), $c.$name);)*
        $f.out.push(b'}');
    }};
}

/// Encodes cycles; keeps the text of the last one's fields. One per log writer.
#[derive(Default)]
pub struct CycleEncoder {
    cache: Vec<Text>,
}

impl CycleEncoder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends the JSON of `c` to `out`.
    pub fn encode(&mut self, c: &Cycle, out: &mut Vec<u8>) {
        // One reservation for the whole message, not one per field.
        out.reserve(1024);
        let mut f = Fields {
            out,
            cache: &mut self.cache,
            next: 0,
        };
        with_cycle_fields!(cycle_fields!(c, f));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::cycle_schema;
    use proptest::prelude::*;
    use serde_json::{Map, Value};

    fn serde_bytes(c: &Cycle) -> Vec<u8> {
        serde_json::to_vec(c).unwrap()
    }

    fn fast_bytes(enc: &mut CycleEncoder, c: &Cycle) -> Vec<u8> {
        let mut out = Vec::new();
        enc.encode(c, &mut out);
        out
    }

    const SPECIAL: [f64; 16] = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        5e-324,
        -2.2250738585072e-310,
        f64::MAX,
        f64::MIN,
        1e16,
        9007199254740993.0,
        1e-7,
        0.1,
        -123456.789,
        1.0,
    ];

    /// A real from a random word: a special value, any bit pattern (NaN payloads and
    /// subnormals included) or a plant-like decimal.
    fn real_from(w: u64) -> f64 {
        match w % 4 {
            0 => SPECIAL[(w >> 2) as usize % SPECIAL.len()],
            1 => f64::from_bits(w.rotate_left(17) ^ 0x9e37_79b9_7f4a_7c15),
            _ => ((w >> 2) % 2_000_000_000) as f64 / 1e6 - 1000.0,
        }
    }

    /// The `Cycle` whose serde form is `cycle_value(Cycle::default())` with each field
    /// replaced from `words` by the field's JSON kind. Generic over the fields: a field
    /// added to `Cycle` gets values here without this test changing, so a fast encoder
    /// that misses it fails.
    fn cycle_from(prev: &Value, words: &[u64], schema: &Value) -> Value {
        let mut map = Map::new();
        let prev = prev.as_object().unwrap();
        assert!(words.len() >= prev.len(), "more fields than random words");
        for ((key, old), &w) in prev.iter().zip(words) {
            // One in four keeps its value, so that the encoder's cache is exercised.
            let new = if w >> 62 == 0 {
                old.clone()
            } else if let Some(names) = schema["properties"][key]["enum"].as_array() {
                names[(w % names.len() as u64) as usize].clone()
            } else if schema["properties"][key]["type"] == "integer" {
                // Every integer field holds a u32; the u64 ones get their edges below.
                Value::from(w as u32)
            } else {
                real_value(real_from(w))
            };
            map.insert(key.clone(), new);
        }
        Value::Object(map)
    }

    fn real_value(v: f64) -> Value {
        if v.is_nan() {
            Value::from("NaN")
        } else if v.is_infinite() {
            Value::from(if v > 0.0 { "inf" } else { "-inf" })
        } else {
            Value::from(v)
        }
    }

    fn to_cycle(v: &Value) -> Cycle {
        serde_json::from_value(v.clone()).unwrap()
    }

    #[test]
    fn the_default_cycle_is_what_serde_writes() {
        let c = Cycle::default();
        assert_eq!(
            String::from_utf8(fast_bytes(&mut CycleEncoder::new(), &c)).unwrap(),
            String::from_utf8(serde_bytes(&c)).unwrap()
        );
    }

    /// Every field set to a value no other field has: a field written under another's
    /// name, or left out, shows.
    #[test]
    fn distinct_values_in_every_field() {
        let schema = cycle_schema();
        let mut v = serde_json::to_value(Cycle::default()).unwrap();
        let fields = v.as_object_mut().unwrap();
        for (i, (key, val)) in fields.iter_mut().enumerate() {
            let p = &schema["properties"][key];
            *val = if let Some(names) = p["enum"].as_array() {
                names[(i + 1) % names.len()].clone()
            } else if p["type"] == "integer" {
                Value::from(1000 + i as u64)
            } else {
                Value::from(i as f64 + 0.25)
            };
        }
        let c = to_cycle(&v);
        // The values went in: no field kept its default.
        let back = serde_json::to_value(c).unwrap();
        assert_eq!(back, v);
        assert_eq!(fast_bytes(&mut CycleEncoder::new(), &c), serde_bytes(&c));
    }

    #[test]
    fn u64_edges() {
        let c = Cycle {
            n: u64::MAX,
            dropped: u64::MAX - 1,
            viewer_dropped: 1 << 53,
            faults: Faults(u32::MAX),
            pass: u32::MAX,
            ..Cycle::default()
        };
        assert_eq!(fast_bytes(&mut CycleEncoder::new(), &c), serde_bytes(&c));
    }

    #[test]
    fn nan_payloads_and_signs_are_plain_nan() {
        let c = Cycle {
            f_e_n: f64::from_bits(0x7ff8_dead_beef_0001),
            x_m: -f64::NAN,
            f_hat_n: f64::from_bits(0xfff0_0000_0000_0001),
            ..Cycle::default()
        };
        assert_eq!(fast_bytes(&mut CycleEncoder::new(), &c), serde_bytes(&c));
    }

    #[test]
    fn every_special_real_in_every_real_field() {
        let mut enc = CycleEncoder::new();
        let schema = cycle_schema();
        let base = serde_json::to_value(Cycle::default()).unwrap();
        for (k, &s) in SPECIAL.iter().enumerate() {
            let mut v = base.clone();
            for (i, (key, val)) in v.as_object_mut().unwrap().iter_mut().enumerate() {
                if schema["properties"][key]["type"].is_array() {
                    // Half the fields hold `s`, the others the rest of the list in turn.
                    let r = if i % 2 == 0 {
                        s
                    } else {
                        SPECIAL[(k + i) % SPECIAL.len()]
                    };
                    *val = real_value(r);
                }
            }
            let c = to_cycle(&v);
            assert_eq!(
                String::from_utf8(fast_bytes(&mut enc, &c)).unwrap(),
                String::from_utf8(serde_bytes(&c)).unwrap()
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// A run of cycles through one encoder (its cache carried over), each field
        /// changing or not from one to the next.
        #[test]
        fn byte_identical_to_serde_json(runs in prop::collection::vec(prop::array::uniform32(any::<u64>()), 1..40),
                                        extra in prop::collection::vec(prop::array::uniform32(any::<u64>()), 1..40)) {
            let schema = cycle_schema();
            let mut enc = CycleEncoder::new();
            let mut prev = serde_json::to_value(Cycle::default()).unwrap();
            for (a, b) in runs.iter().zip(extra.iter().cycle()) {
                let words: Vec<u64> = a.iter().chain(b.iter()).copied().collect();
                let v = cycle_from(&prev, &words, &schema);
                let c = to_cycle(&v);
                let fast = fast_bytes(&mut enc, &c);
                let slow = serde_bytes(&c);
                prop_assert_eq!(String::from_utf8(fast).unwrap(), String::from_utf8(slow).unwrap());
                prev = v;
            }
        }
    }
}
