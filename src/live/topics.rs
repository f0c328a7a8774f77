//! The live channels (the log's topics and schemas) and a record's messages on them, in
//! the log's own encoding: the same functions as the log writer, so the same bytes.

use super::protocol::Channel;
use crate::cycle::Cycle;
use crate::engine::Record;
use crate::event;
use crate::log::encode::{self, CycleEncoder};
use crate::log::schema::{
    cycle_schema_text, CAN_FRAME_SCHEMA, CAN_RX_TOPIC, CAN_SCHEMA_NAME, CAN_TX_TOPIC, CYCLE_SCHEMA_NAME,
    CYCLE_TOPIC, EVENT_TOPIC, FOXGLOVE_LOG_SCHEMA, LOG_SCHEMA_NAME, MESSAGE_ENCODING, SCHEMA_ENCODING,
};

/// A live channel's id (fixed for the run: a client caches schemas by id).
pub const CYCLE_CHANNEL: u32 = 1;
pub const EVENT_CHANNEL: u32 = 2;
pub const CAN_TX_CHANNEL: u32 = 3;
pub const CAN_RX_CHANNEL: u32 = 4;
/// Channel ids run from 1 to this.
pub const MAX_CHANNEL: u32 = 4;

fn channel(id: u32, topic: &'static str, schema_name: &'static str, schema: String) -> Channel {
    Channel {
        id,
        topic,
        encoding: MESSAGE_ENCODING,
        schema_name,
        schema,
        schema_encoding: SCHEMA_ENCODING,
    }
}

/// The run's channels: the cycles and events, and the CAN frames when the log has them.
pub fn channels(can_frames: bool) -> Vec<Channel> {
    let mut v = vec![
        channel(CYCLE_CHANNEL, CYCLE_TOPIC, CYCLE_SCHEMA_NAME, cycle_schema_text()),
        channel(
            EVENT_CHANNEL,
            EVENT_TOPIC,
            LOG_SCHEMA_NAME,
            FOXGLOVE_LOG_SCHEMA.to_string(),
        ),
    ];
    if can_frames {
        let can = |id, topic| channel(id, topic, CAN_SCHEMA_NAME, CAN_FRAME_SCHEMA.to_string());
        v.push(can(CAN_TX_CHANNEL, CAN_TX_TOPIC));
        v.push(can(CAN_RX_CHANNEL, CAN_RX_TOPIC));
    }
    v
}

/// Turns records into messages as the log's sink does: the events that two consecutive
/// periods imply (`event::changes`) come before the period, at its log time.
#[derive(Default)]
pub struct Encoder {
    cycles: CycleEncoder,
    prev: Option<Cycle>,
    json: Vec<u8>,
}

impl Encoder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Calls `emit(channel, log_time_ns, payload)` for each message of `r` on a channel
    /// `wanted` says someone subscribes to (the others are not encoded).
    pub fn record(
        &mut self,
        r: &Record,
        wanted: impl Fn(u32) -> bool,
        mut emit: impl FnMut(u32, u64, &[u8]),
    ) {
        let json = &mut self.json;
        match r {
            Record::Cycle { cycle, log_time_ns } => {
                if let (Some(prev), true) = (self.prev, wanted(EVENT_CHANNEL)) {
                    event::changes(&prev, cycle, &mut |e| {
                        json.clear();
                        if encode::event_json(&e, *log_time_ns, json).is_ok() {
                            emit(EVENT_CHANNEL, *log_time_ns, json);
                        }
                    });
                }
                self.prev = Some(*cycle);
                if wanted(CYCLE_CHANNEL) {
                    json.clear();
                    self.cycles.encode(cycle, json);
                    emit(CYCLE_CHANNEL, *log_time_ns, json);
                }
            }
            Record::Event { event, log_time_ns } => {
                json.clear();
                if wanted(EVENT_CHANNEL) && encode::event_json(event, *log_time_ns, json).is_ok() {
                    emit(EVENT_CHANNEL, *log_time_ns, json);
                }
            }
            Record::Command {
                confirmation,
                log_time_ns,
            } => {
                json.clear();
                if wanted(EVENT_CHANNEL)
                    && encode::event_json(&confirmation.event(), *log_time_ns, json).is_ok()
                {
                    emit(EVENT_CHANNEL, *log_time_ns, json);
                }
            }
            Record::Frame { frame, log_time_ns } => {
                let ch = if frame.rx { CAN_RX_CHANNEL } else { CAN_TX_CHANNEL };
                json.clear();
                if wanted(ch) && encode::frame_json(frame, json).is_ok() {
                    emit(ch, *log_time_ns, json);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Phase;
    use crate::event::{Event, EventKind};

    #[test]
    fn the_channels_are_the_logs_topics_and_schemas() {
        let c = channels(false);
        let topics: Vec<_> = c.iter().map(|c| (c.id, c.topic, c.schema_name)).collect();
        assert_eq!(
            topics,
            [
                (1, "/saac/cycle", "saac.Cycle"),
                (2, "/saac/event", "foxglove.Log")
            ]
        );
        assert_eq!(c[0].schema, cycle_schema_text());
        assert!(c
            .iter()
            .all(|c| c.encoding == "json" && c.schema_encoding == "jsonschema"));
        let can = channels(true);
        assert_eq!(can[2].topic, "/can/tx");
        assert_eq!(can[3].topic, "/can/rx");
        assert_eq!(can[3].schema_name, "saac.CanFrame");
        assert!(can.iter().all(|c| c.id >= 1 && c.id <= MAX_CHANNEL));
    }

    fn cycle(n: u64, phase: Phase) -> Record {
        Record::Cycle {
            cycle: Cycle {
                n,
                phase,
                ..Cycle::default()
            },
            log_time_ns: 1000 + n,
        }
    }

    #[test]
    fn a_period_is_the_logs_bytes_and_a_phase_change_comes_before_it() {
        let mut enc = Encoder::new();
        let mut got = Vec::new();
        for r in [cycle(0, Phase::Free), cycle(1, Phase::Contact)] {
            enc.record(&r, |_| true, |ch, t, p| got.push((ch, t, p.to_vec())));
        }
        assert_eq!(got.len(), 3);
        let mut log = Vec::new();
        CycleEncoder::new().encode(
            &Cycle {
                n: 1,
                phase: Phase::Contact,
                ..Cycle::default()
            },
            &mut log,
        );
        assert_eq!((got[1].0, got[1].1), (EVENT_CHANNEL, 1001));
        assert_eq!((got[2].0, got[2].1, &got[2].2), (CYCLE_CHANNEL, 1001, &log));
        let e = Event {
            t_s: 0.0,
            kind: EventKind::RunStarted,
        };
        let mut want = Vec::new();
        encode::event_json(&e, 5, &mut want).unwrap();
        let mut ev = Vec::new();
        enc.record(
            &Record::Event {
                event: e,
                log_time_ns: 5,
            },
            |_| true,
            |_, _, p| ev = p.to_vec(),
        );
        assert_eq!(ev, want);
        // Nobody subscribed: nothing encoded.
        let mut none = 0;
        enc.record(&cycle(2, Phase::Free), |_| false, |_, _, _| none += 1);
        assert_eq!(none, 0);
    }
}
