//! The loop's hand-off: every record to the log ring, periods and events to the viewers,
//! frames too to the frame viewers.

use super::super::{Pace, Record};
use saac_core::event::{Event, EventKind};

pub(super) struct Out {
    log: rtrb::Producer<Record>,
    viewers: Vec<rtrb::Producer<Record>>,
    /// Viewers that take the frames too (the live view).
    frame_viewers: Vec<rtrb::Producer<Record>>,
    pace: Pace,
    /// Records the log ring could not take (realtime only).
    pub dropped: u64,
    /// Records the viewer rings could not take, summed over viewers.
    pub viewer_dropped: u64,
}

impl Out {
    pub fn new(
        log: rtrb::Producer<Record>,
        viewers: Vec<rtrb::Producer<Record>>,
        frame_viewers: Vec<rtrb::Producer<Record>>,
        pace: Pace,
    ) -> Self {
        Out {
            log,
            viewers,
            frame_viewers,
            pace,
            dropped: 0,
            viewer_dropped: 0,
        }
    }

    /// A period or an event, for the log and the viewers.
    pub fn push(&mut self, r: Record) {
        self.push_log(r);
        for v in self.viewers.iter_mut().chain(self.frame_viewers.iter_mut()) {
            Self::push_viewer(v, r, &mut self.viewer_dropped);
        }
    }

    /// A viewer that falls behind loses records, never the loop's time.
    fn push_viewer(v: &mut rtrb::Producer<Record>, r: Record, dropped: &mut u64) {
        if v.push(r).is_err() && !v.is_abandoned() {
            *dropped += 1;
        }
    }

    /// A frame for the log and the frame viewers (the console draws periods, not frames).
    pub fn push_frame(&mut self, frame: crate::backend::LoggedFrame, log_time_ns: u64) {
        let r = Record::Frame { frame, log_time_ns };
        self.push_log(r);
        for v in &mut self.frame_viewers {
            Self::push_viewer(v, r, &mut self.viewer_dropped);
        }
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
