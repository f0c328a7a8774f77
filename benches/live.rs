//! The live view's cost per record on its own thread: the ring drain, the encoding (the
//! log's encoders) and the fan-out into each subscriber's queue, for 200 periods (one
//! second at 200 Hz) with 0, 1 and 8 clients subscribed to `/saac/cycle` and `/saac/event`.
//! Each field changes every period, so the encoder's cache helps as little as it can.
//!
//! `cargo bench --features bench --bench live`

use std::hint::black_box;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use saac_console::cycle::{Cycle, Phase};
use saac_console::engine::Record;
use saac_console::live::drain::drain_once;
use saac_console::live::fanout::Fanout;
use saac_console::live::protocol::Subscription;
use saac_console::live::topics::{Encoder, CYCLE_CHANNEL, EVENT_CHANNEL};

const PERIODS: u64 = 200;

fn cycle(n: u64) -> Record {
    let x = n as f64 * 1e-3;
    Record::Cycle {
        cycle: Cycle {
            n,
            t_s: n as f64 * 0.005,
            f_d_n: 10.0,
            f_e_n: 10.0 + x.sin(),
            f_hat_n: 10.0 + x.cos(),
            e_f_n: x.sin(),
            x_m: 0.1 + x * 1e-3,
            x_c_m: 0.1 + x * 1.1e-3,
            compute_us: 14.0 + (n % 7) as f64,
            phase: if n % 100 == 0 {
                Phase::Contact
            } else {
                Phase::Tracking
            },
            ..Cycle::default()
        },
        log_time_ns: 1_700_000_000_000_000_000 + n * 5_000_000,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("live_drain");
    g.throughput(Throughput::Elements(PERIODS));
    for clients in [0usize, 1, 8] {
        let fanout = Fanout::new(8, 2, Arc::new(|_| {}));
        let mut ends: Vec<_> = (0..clients)
            .map(|_| fanout.join("127.0.0.1:1".parse().unwrap()).unwrap())
            .collect();
        for e in &ends {
            for (id, ch) in [(1, CYCLE_CHANNEL), (2, EVENT_CHANNEL)] {
                fanout
                    .subscribe(e.id, Subscription { id, channel_id: ch })
                    .unwrap();
            }
        }
        let (mut tx, mut rx) = rtrb::RingBuffer::<Record>::new(PERIODS as usize);
        let mut enc = Encoder::new();
        let mut n = 0;
        g.bench_function(format!("{clients}_clients"), |b| {
            b.iter(|| {
                for _ in 0..PERIODS {
                    let _ = tx.push(cycle(n));
                    n += 1;
                }
                black_box(drain_once(&mut rx, &mut enc, &fanout));
                // The clients' tasks take their messages (not timed apart: a few ns each).
                for e in &mut ends {
                    while e.try_next().is_some() {}
                }
            })
        });
        assert_eq!(fanout.len(), clients, "no client was dropped");
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
