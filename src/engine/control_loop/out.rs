//! The loop's hand-off: every record to the log ring, periods and events to the viewers.

use super::super::{Pace, Record};
use crate::event::{Event, EventKind};

pub(super) struct Out {
    log: rtrb::Producer<Record>,
    viewers: Vec<rtrb::Producer<Record>>,
    pace: Pace,
    /// Records the log ring could not take (realtime only).
    pub dropped: u64,
    /// Records the viewer rings could not take, summed over viewers.
    pub viewer_dropped: u64,
}

impl Out {
    pub fn new(log: rtrb::Producer<Record>, viewers: Vec<rtrb::Producer<Record>>, pace: Pace) -> Self {
        Out {
            log,
            viewers,
            pace,
            dropped: 0,
            viewer_dropped: 0,
        }
    }

    /// A period or an event, for the log and the viewers.
    pub fn push(&mut self, r: Record) {
        self.push_log(r);
        // A viewer that falls behind loses periods, never the loop's time.
        for v in &mut self.viewers {
            if v.push(r).is_err() && !v.is_abandoned() {
                self.viewer_dropped += 1;
            }
        }
    }

    /// A frame for the log only (viewers draw periods, not frames).
    pub fn push_frame(&mut self, frame: crate::backend::LoggedFrame, log_time_ns: u64) {
        self.push_log(Record::Frame { frame, log_time_ns });
    }

    pub fn event(&mut self, t_s: f64, kind: EventKind, log_time_ns: u64) {
        self.push(Record::Event {
            event: Event { t_s, kind },
            log_time_ns,
        });
    }

    pub fn confirm(&mut self, confirmation: super::super::Confirmation, log_time_ns: u64) {
        self.push(Record::Command {
            confirmation,
            log_time_ns,
        });
    }

    /// Into the log ring. A full ring drops the record at realtime pace and counts it;
    /// fast pace waits for room: simulated time can wait for the log, real time cannot.
    fn push_log(&mut self, mut r: Record) {
        loop {
            match self.log.push(r) {
                Ok(()) => return,
                Err(rtrb::PushError::Full(back)) => {
                    if self.pace == Pace::Realtime || self.log.is_abandoned() {
                        self.dropped += 1;
                        return;
                    }
                    r = back;
                    std::thread::yield_now();
                }
            }
        }
    }
}
