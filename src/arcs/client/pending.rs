//! The requests in flight, by id: a fixed table (no allocation in the loop), so a reply
//! is matched to what it answers and to the period (round) it belongs to. An id not in
//! the table is a reply to nothing we asked: a protocol fault.

/// What a request asked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    ServoOn,
    ServoOff,
    ServoJoint,
    Joints,
    Force,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Entry {
    pub id: u64,
    pub kind: Kind,
    /// The round (command number) the request belongs to.
    pub round: u64,
}

/// About 20 periods of three requests: more in flight means the cabinet has stalled,
/// and the loop has held on `late` long before.
pub(crate) const CAPACITY: usize = 64;

pub(crate) struct Pending {
    slots: [Option<Entry>; CAPACITY],
    len: usize,
}

impl Pending {
    pub fn new() -> Pending {
        Pending {
            slots: [None; CAPACITY],
            len: 0,
        }
    }

    /// Add a request; `false` if the table is full (the request must not be sent).
    pub fn insert(&mut self, e: Entry) -> bool {
        match self.slots.iter_mut().find(|s| s.is_none()) {
            Some(s) => {
                *s = Some(e);
                self.len += 1;
                true
            }
            None => false,
        }
    }

    /// The request `id` answers, removed from the table.
    pub fn take(&mut self, id: u64) -> Option<Entry> {
        let s = self.slots.iter_mut().find(|s| s.is_some_and(|e| e.id == id))?;
        self.len -= 1;
        s.take()
    }

    #[cfg(test)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether a request of this kind is still unanswered.
    pub fn has(&self, kind: Kind) -> bool {
        self.slots.iter().flatten().any(|e| e.kind == kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(id: u64) -> Entry {
        Entry {
            id,
            kind: Kind::Joints,
            round: id / 3,
        }
    }

    #[test]
    fn a_reply_takes_its_request_once_and_the_table_is_bounded() {
        let mut p = Pending::new();
        for id in 0..CAPACITY as u64 {
            assert!(p.insert(e(id)));
        }
        assert!(!p.insert(e(1000)), "full");
        assert_eq!(p.len(), CAPACITY);
        assert_eq!(p.take(7), Some(e(7)));
        assert_eq!(p.take(7), None, "answered twice");
        assert_eq!(p.take(1000), None, "never asked");
        assert!(p.insert(e(1000)));
        assert_eq!(p.take(1000), Some(e(1000)));
        assert_eq!(p.len(), CAPACITY - 1);
        assert!(p.has(Kind::Joints));
        assert!(!p.has(Kind::ServoOff));
    }
}
