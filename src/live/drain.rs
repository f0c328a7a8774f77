//! The ring drain: every few ms, everything the control thread pushed into the live
//! view's ring is taken, encoded and handed to the fan-out. It never waits on a client
//! (the fan-out only `try_send`s), so the ring empties at its pace whatever they do.

use std::time::Duration;

use super::fanout::Fanout;
use super::topics::Encoder;
use crate::engine::Record;

/// How often the ring is emptied: at 200 Hz one or two periods a time, and the ring
/// (`super::RING_CAPACITY`) holds seconds of them.
pub const DRAIN_EVERY: Duration = Duration::from_millis(5);

/// Drain `ring` until the control thread has gone (its producer dropped) and the ring is
/// empty; returns the records taken.
pub async fn run(mut ring: rtrb::Consumer<Record>, fanout: Fanout) -> u64 {
    let mut enc = Encoder::new();
    let mut tick = tokio::time::interval(DRAIN_EVERY);
    // A late tick (a stalled host) drains once, not in a burst of catch-ups.
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut taken = 0u64;
    loop {
        tick.tick().await;
        let abandoned = ring.is_abandoned();
        taken += drain_once(&mut ring, &mut enc, &fanout);
        // Abandoned before the pop: everything it pushed has been taken.
        if abandoned {
            return taken;
        }
    }
}

/// Everything in the ring now; returns how many records.
pub fn drain_once(ring: &mut rtrb::Consumer<Record>, enc: &mut Encoder, fanout: &Fanout) -> u64 {
    let wanted = fanout.wanted();
    let mut n = 0;
    while let Ok(r) = ring.pop() {
        n += 1;
        enc.record(
            &r,
            |ch| wanted & (1u64 << ch.min(63)) != 0,
            |ch, t, payload| fanout.send(ch, t, payload),
        );
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::Cycle;
    use crate::live::protocol::Subscription;
    use std::sync::Arc;

    #[test]
    fn a_drain_empties_the_ring_with_or_without_subscribers() {
        let (mut tx, mut rx) = rtrb::RingBuffer::<Record>::new(64);
        let fanout = Fanout::new(8, 2, Arc::new(|_| {}));
        let mut enc = Encoder::new();
        let cycle = |n| Record::Cycle {
            cycle: Cycle {
                n,
                ..Cycle::default()
            },
            log_time_ns: n,
        };
        for n in 0..64 {
            tx.push(cycle(n)).unwrap();
        }
        assert_eq!(drain_once(&mut rx, &mut enc, &fanout), 64);
        let mut c = fanout.join("127.0.0.1:2".parse().unwrap()).unwrap();
        fanout
            .subscribe(c.id, Subscription { id: 0, channel_id: 1 })
            .unwrap();
        for n in 64..74 {
            tx.push(cycle(n)).unwrap();
        }
        assert_eq!(drain_once(&mut rx, &mut enc, &fanout), 10);
        assert_eq!(c.rx.len(), 10);
        assert!(c.rx.try_recv().is_ok());
    }
}
