//! Whether each period's state came in time, on the control thread: the state answering
//! the newest command (round) must be in when the next period reads it. Counted once a
//! round; `limit` late rounds in a row raise `late`.

#[derive(Debug, Clone, Copy)]
pub(crate) struct Lateness {
    checked_round: u64,
    in_a_row: u32,
    limit: u32,
}

/// The verdict on one read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    /// Already judged, or nothing asked yet (round 0: the state of the connect).
    Nothing,
    InTime,
    Late,
    /// Late, and the `limit`-th in a row: raise the fault (the count starts again).
    TooLate,
}

impl Lateness {
    pub fn new(limit: u32) -> Lateness {
        Lateness {
            checked_round: 0,
            in_a_row: 0,
            limit: limit.max(1),
        }
    }

    /// `round`: the newest command; `answered`: whether its state is in.
    pub fn judge(&mut self, round: u64, answered: bool) -> Verdict {
        if round == 0 || round == self.checked_round {
            return Verdict::Nothing;
        }
        self.checked_round = round;
        if answered {
            self.in_a_row = 0;
            return Verdict::InTime;
        }
        self.in_a_row += 1;
        if self.in_a_row >= self.limit {
            self.in_a_row = 0;
            Verdict::TooLate
        } else {
            Verdict::Late
        }
    }

    pub fn reset(&mut self) {
        self.in_a_row = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_late_rounds_in_a_row_raise_and_one_in_time_starts_the_count_again() {
        let mut l = Lateness::new(3);
        assert_eq!(l.judge(0, false), Verdict::Nothing);
        assert_eq!(l.judge(1, true), Verdict::InTime);
        assert_eq!(l.judge(2, false), Verdict::Late);
        assert_eq!(l.judge(2, false), Verdict::Nothing, "judged once a round");
        assert_eq!(l.judge(3, false), Verdict::Late);
        assert_eq!(l.judge(4, true), Verdict::InTime);
        assert_eq!(l.judge(5, false), Verdict::Late);
        assert_eq!(l.judge(6, false), Verdict::Late);
        assert_eq!(l.judge(7, false), Verdict::TooLate);
        assert_eq!(l.judge(8, false), Verdict::Late);
    }
}
