//! A long run is drawn from the review's min/max overview, not its raw periods, and
//! nothing is lost: a spike of one period in an hour survives as a plotted maximum (and a
//! dip as a minimum), at a count of points bounded by the figure's width.

use saac_console::cycle::Cycle;
use saac_console::plot::chart::Data;
use saac_console::plot::signals::Signal;
use saac_console::plot::{build, Options, RunInput};

const HOUR: usize = 720_000;

fn f_e_points(fig: &saac_console::plot::Figure) -> Vec<(f64, f64)> {
    let force = fig.panels.iter().find(|p| p.y_label == "force, N").unwrap();
    let s = force.series.iter().find(|s| s.label == "f_e").unwrap();
    match &s.data {
        Data::Line(p) => p.clone(),
        Data::Band(_) => panic!("f_e is a line"),
    }
}

#[test]
fn a_one_period_spike_in_an_hour_survives() {
    // 10 N throughout, but period 400,001 reads 57.25 N and period 123,457 reads −3.5 N.
    let (spike_at, dip_at) = (400_001usize, 123_457usize);
    let cycles: Vec<Cycle> = (0..HOUR)
        .map(|n| Cycle {
            n: n as u64,
            t_s: n as f64 * 0.005,
            f_d_n: 10.0,
            f_e_n: match n {
                n if n == spike_at => 57.25,
                n if n == dip_at => -3.5,
                _ => 10.0,
            },
            ..Cycle::default()
        })
        .collect();
    let opts = Options {
        signals: Some(vec![Signal::FE]),
        size_px: Some((1200, 400)),
        ..Options::default()
    };
    let fig = build(&[RunInput::new("hour", &cycles)], &opts).unwrap();
    let pts = f_e_points(&fig);
    // Decimated: far fewer points than periods, at most 16 a pixel column.
    assert!(pts.len() < 16 * 1200 && pts.len() > 1200, "{}", pts.len());
    let max = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let min = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert_eq!((max, min), (57.25, -3.5));
    // Each extreme sits in its bucket: within one bucket's time of the period.
    let at = |v: f64| pts.iter().find(|p| p.1 == v).unwrap().0;
    let bucket_s = 3600.0 / (pts.len() as f64 / 2.0);
    assert!(
        (at(57.25) - spike_at as f64 * 0.005).abs() <= bucket_s,
        "{}",
        at(57.25)
    );
    assert!(
        (at(-3.5) - dip_at as f64 * 0.005).abs() <= bucket_s,
        "{}",
        at(-3.5)
    );
    // Every other point is the flat 10 N.
    assert_eq!(pts.iter().filter(|p| p.1 != 10.0).count(), 2);

    // Zoomed to 2 s around the spike: the raw periods (400 or 401 of them, as the ends'
    // times round), the spike among them.
    let t = spike_at as f64 * 0.005;
    let opts = Options {
        window_s: Some([t - 1.0, t + 1.0]),
        ..opts
    };
    let fig = build(&[RunInput::new("hour", &cycles)], &opts).unwrap();
    let pts = f_e_points(&fig);
    assert!((400..=401).contains(&pts.len()), "{}", pts.len());
    assert!(pts.windows(2).all(|w| (w[1].0 - w[0].0 - 0.005).abs() < 1e-9));
    assert!(pts.contains(&(t, 57.25)));
}
