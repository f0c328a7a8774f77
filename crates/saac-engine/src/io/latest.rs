//! The newest value from an I/O task to the control thread: a triple buffer, so the
//! writer never waits for the reader and the reader never waits for the writer, and the
//! reader always gets the newest complete value (never a torn one). No allocation after
//! `new`.

use triple_buffer::{triple_buffer, Input, Output};

/// A value with the sequence number it was published under (0: nothing yet).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stamped<T> {
    pub seq: u64,
    pub value: T,
}

pub struct Writer<T: Send> {
    input: Input<Stamped<T>>,
    seq: u64,
}

pub struct Reader<T: Send> {
    output: Output<Stamped<T>>,
}

/// A cell holding `initial` under sequence 0.
pub fn cell<T: Copy + Send>(initial: T) -> (Writer<T>, Reader<T>) {
    let (input, output) = triple_buffer(&Stamped {
        seq: 0,
        value: initial,
    });
    (Writer { input, seq: 0 }, Reader { output })
}

impl<T: Copy + Send> Writer<T> {
    /// Publish a new value; returns its sequence number (1, 2, …).
    pub fn publish(&mut self, value: T) -> u64 {
        self.seq += 1;
        self.input.write(Stamped { seq: self.seq, value });
        self.seq
    }
}

impl<T: Copy + Send> Reader<T> {
    /// The newest value published (or the initial one under sequence 0).
    pub fn newest(&mut self) -> Stamped<T> {
        *self.output.read()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reader_sees_the_newest_value_and_its_sequence() {
        let (mut w, mut r) = cell([0.0f64; 2]);
        assert_eq!(
            r.newest(),
            Stamped {
                seq: 0,
                value: [0.0, 0.0]
            }
        );
        w.publish([1.0, 2.0]);
        w.publish([3.0, 4.0]);
        assert_eq!(
            r.newest(),
            Stamped {
                seq: 2,
                value: [3.0, 4.0]
            }
        );
        assert_eq!(r.newest().seq, 2, "reading again gives the same value");
    }

    #[test]
    fn a_reader_on_another_thread_never_sees_a_torn_value() {
        let (mut w, mut r) = cell([0u64; 8]);
        let t = std::thread::spawn(move || {
            for i in 1..=20_000u64 {
                w.publish([i; 8]);
            }
        });
        let mut last = 0;
        while last < 20_000 {
            let s = r.newest();
            assert!(s.value.iter().all(|v| *v == s.value[0]), "torn: {:?}", s.value);
            assert!(s.seq >= last, "sequence went back");
            assert_eq!(s.value[0], s.seq);
            last = s.seq;
        }
        t.join().unwrap();
    }
}
