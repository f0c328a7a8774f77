//! The console's own bounded history of periods: the newest `keep` cycles, always as one
//! contiguous slice, so that the chart widgets take `&[Cycle]` (the same widgets draw a
//! whole logged run in review).

use crate::cycle::Cycle;

/// The last `keep` cycles. Stored in a `Vec` of twice that capacity: when it is full the
/// older half is dropped in one move, so a push costs O(1) amortised and the slice never
/// wraps (a `VecDeque` would have to be rotated before every frame).
#[derive(Debug, Clone)]
pub struct History {
    keep: usize,
    buf: Vec<Cycle>,
}

impl History {
    /// A history of at least one cycle.
    pub fn new(keep: usize) -> Self {
        let keep = keep.max(1);
        History {
            keep,
            buf: Vec::with_capacity(2 * keep),
        }
    }

    pub fn push(&mut self, c: Cycle) {
        if self.buf.len() >= 2 * self.keep {
            let cut = self.buf.len() - self.keep;
            self.buf.drain(..cut);
        }
        self.buf.push(c);
    }

    /// The newest `keep` cycles (or fewer), oldest first.
    pub fn as_slice(&self) -> &[Cycle] {
        let from = self.buf.len().saturating_sub(self.keep);
        &self.buf[from..]
    }

    pub fn last(&self) -> Option<&Cycle> {
        self.buf.last()
    }

    pub fn keep(&self) -> usize {
        self.keep
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cyc(n: u64) -> Cycle {
        Cycle {
            n,
            t_s: n as f64 * 0.005,
            ..Cycle::default()
        }
    }

    #[test]
    fn keeps_the_newest_in_order() {
        let mut h = History::new(3);
        assert!(h.as_slice().is_empty());
        for n in 0..10 {
            h.push(cyc(n));
            let s = h.as_slice();
            assert_eq!(s.len(), (n as usize + 1).min(3));
            assert_eq!(s.last().map(|c| c.n), Some(n));
            assert!(s.windows(2).all(|w| w[1].n == w[0].n + 1));
        }
        assert_eq!(h.as_slice().iter().map(|c| c.n).collect::<Vec<_>>(), [7, 8, 9]);
        // Never more than twice the kept length in memory.
        assert!(h.buf.len() <= 6);
    }
}
