//! `saac plot` against what the logs hold, read back independently: the SVG parsed as
//! XML (legend entries, axis labels, the title from the metadata, a marker per event,
//! the shading of the phases the window saw), the PNG decoded (its size, text in the
//! title, curve pixels), drawn with no system font.

use crate::common_review;

use std::collections::{BTreeSet, HashSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common_review::{hand_task_log, logged_run, MINUTE_NS, START_NS};
use saac_console::cycle::{ControllerKind, Cycle, Phase, TaskState};
use saac_console::log::read_log;

const BIN: &str = env!("CARGO_BIN_EXE_saac");

fn plot(args: &[&std::ffi::OsStr]) -> Output {
    // No fontconfig and no font folders to find: the PNG's text is the embedded font's.
    let empty = tempfile::tempdir().unwrap();
    Command::new(BIN)
        .arg("plot")
        .args(args)
        .env("FONTCONFIG_FILE", "/nonexistent/fonts.conf")
        .env("FONTCONFIG_PATH", empty.path())
        .env("XDG_DATA_HOME", empty.path())
        .env("HOME", empty.path())
        .output()
        .unwrap()
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn s1_pair(dir: &Path) -> (PathBuf, PathBuf) {
    let saac = logged_run(dir, "s1-saac.mcap", "paper-s1", None, &[], START_NS);
    let aac = logged_run(
        dir,
        "s1-aac.mcap",
        "paper-s1",
        Some(ControllerKind::Aac),
        &[],
        START_NS + MINUTE_NS,
    );
    (aac, saac)
}

fn texts(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("the SVG is XML");
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

/// `<polyline>`s stroked in `colour` (`#RRGGBB`) that are vertical lines.
fn vertical_lines(svg: &str, colour: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
        .filter(|n| {
            let xs: BTreeSet<&str> = n
                .attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| p.split(',').next())
                .collect();
            xs.len() == 1
        })
        .count()
}

fn rect_fills(svg: &str) -> BTreeSet<String> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("rect"))
        .filter_map(|n| n.attribute("fill").map(str::to_string))
        .collect()
}

/// The phases' backgrounds (`plot::style::phase`), written out.
const FREE: &str = "#EEF0F5";
const CONTACT: &str = "#FDE7CB";
const TRACKING: &str = "#DDF2DD";

#[test]
fn an_overlay_svg_has_its_legend_axes_title_and_markers() {
    let tmp = tempfile::tempdir().unwrap();
    let (aac, saac) = s1_pair(tmp.path());
    let out = tmp.path().join("s1.svg");
    let o = plot(&[
        aac.as_os_str(),
        saac.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    ok(&o);
    let svg = std::fs::read_to_string(&out).unwrap();
    let t = texts(&svg);
    let has = |s: &str| t.iter().any(|x| x == s);
    // The title from the metadata: the profile both logs name, the controllers in order.
    let meta = read_log(&aac, false).unwrap().meta.unwrap();
    assert_eq!(meta.profile_name, "paper-s1");
    assert!(has(&format!("{} — aac vs saac", meta.profile_name)), "{t:?}");
    // The start times (START_NS is 2026-06-12 17:05:01 UTC, the second log a minute on).
    let dates = t.iter().find(|x| x.contains("started")).unwrap();
    assert!(
        dates.contains("s1-aac.mcap started 2026-06-12 17:06:01Z")
            && dates.contains("s1-saac.mcap started 2026-06-12 17:05:01Z"),
        "{dates}"
    );
    for label in [
        "f_e",
        "f_d",
        "f_d ± 5 %",
        "f_hat_e",
        "x",
        "x_c",
        "x_d",
        "x_hat_e",
        "k_hat_e",
    ] {
        for run in ["s1-aac.mcap (aac)", "s1-saac.mcap (saac)"] {
            assert!(has(&format!("{label} · {run}")), "{label} · {run}: {t:?}");
        }
    }
    for axis in [
        "force, N",
        "position, m",
        "stiffness, N/m",
        "surface, m",
        "time, s",
    ] {
        assert!(has(axis), "{axis}: {t:?}");
    }
    // Ticks of the time axis reach the runs' end (20 s).
    assert!(has("20") || has("18"), "{t:?}");
}

#[test]
fn one_marker_per_event_and_the_shading_of_the_phases_seen() {
    let tmp = tempfile::tempdir().unwrap();
    let log = logged_run(tmp.path(), "s1.mcap", "paper-s1", None, &[], START_NS);
    let contents = read_log(&log, false).unwrap();
    let events = contents.events.len();
    assert!(events >= 3, "run start, phases, run end: {events}");
    // Every event is info or lower here: the info marker's colour (style::EVENT_INFO).
    assert!(contents.events.iter().all(|e| e.level < 3));
    let out = tmp.path().join("s1.svg");
    ok(&plot(&[log.as_os_str(), "--out".as_ref(), out.as_os_str()]));
    let svg = std::fs::read_to_string(&out).unwrap();
    // Four time panels (force, position, k_hat, x_hat), each with every marker.
    assert_eq!(vertical_lines(&svg, "#7850AA"), 4 * events);
    // The phases the run went through, from its periods.
    let seen: HashSet<Phase> = contents.cycles.iter().map(|c| c.phase).collect();
    assert_eq!(seen.len(), 3);
    let fills = rect_fills(&svg);
    for f in [FREE, CONTACT, TRACKING] {
        assert!(fills.contains(f), "{f}: {fills:?}");
    }
    let t = texts(&svg);
    for k in ["free", "contact", "tracking"] {
        assert!(t.iter().any(|x| x == k), "{k}");
    }
    // 10–20 s the run is tracking throughout (it settles by 4 s): only that shade, and
    // only the markers in the window (the run's end at 19.995 s).
    let late = contents
        .cycles
        .iter()
        .filter(|c| c.t_s >= 10.0)
        .map(|c| c.phase)
        .collect::<HashSet<_>>();
    assert_eq!(late, HashSet::from([Phase::Tracking]));
    let out = tmp.path().join("late.svg");
    ok(&plot(&[
        log.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--window".as_ref(),
        "10:20".as_ref(),
        "--signals".as_ref(),
        "force".as_ref(),
    ]));
    let svg = std::fs::read_to_string(&out).unwrap();
    let fills = rect_fills(&svg);
    assert!(
        fills.contains(TRACKING) && !fills.contains(CONTACT) && !fills.contains(FREE),
        "{fills:?}"
    );
    let first = contents.cycle_log_times_ns[0];
    let in_window = contents
        .events
        .iter()
        .filter(|e| {
            let t = (e.log_time_ns - first) as f64 * 1e-9;
            (10.0..=20.0).contains(&t)
        })
        .count();
    assert_eq!(vertical_lines(&svg, "#7850AA"), in_window);
    let t = texts(&svg);
    assert!(t.iter().any(|x| x == "force, N") && !t.iter().any(|x| x == "position, m"));
}

#[test]
fn contact_alignment_puts_each_contact_at_zero() {
    let tmp = tempfile::tempdir().unwrap();
    let (aac, saac) = s1_pair(tmp.path());
    let out = tmp.path().join("c.svg");
    ok(&plot(&[
        aac.as_os_str(),
        saac.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--align".as_ref(),
        "contact".as_ref(),
        "--window".as_ref(),
        "-1:3".as_ref(),
    ]));
    let svg = std::fs::read_to_string(&out).unwrap();
    let t = texts(&svg);
    assert!(t.iter().any(|x| x == "time from contact, s"), "{t:?}");
    // Each run's "phase free→contact" marker: at x = 0, so both at one pixel column.
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let column = |label: &str| {
        doc.descendants()
            .filter(|n| n.has_tag_name("text") && n.text().is_some_and(|s| s.trim() == label))
            .count()
    };
    assert_eq!(column("phase free→contact"), 2, "{t:?}");
    let mut xs = Vec::new();
    for c in ["#8FBBD9", "#EA9393"] {
        // The runs' marker colours (style::lighter of their colours).
        let doc = roxmltree::Document::parse(&svg).unwrap();
        let mut col: Vec<i64> = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(c))
            .filter_map(|n| n.attribute("points")?.split(',').next()?.trim().parse().ok())
            .collect();
        col.sort();
        col.dedup();
        xs.push(col);
    }
    // Both runs have a marker at the same column (their contacts); AAC's start is earlier.
    let common: Vec<&i64> = xs[0].iter().filter(|x| xs[1].contains(x)).collect();
    assert!(!common.is_empty(), "{xs:?}");
}

/// Decodes an 8-bit RGB PNG: (width, height, pixels).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(
        (info.color_type, info.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight)
    );
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn a_png_has_the_size_asked_for_text_and_curves() {
    let tmp = tempfile::tempdir().unwrap();
    let log = logged_run(tmp.path(), "s1.mcap", "paper-s1", None, &[], START_NS);
    let out = tmp.path().join("s1.png");
    ok(&plot(&[
        log.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--size".as_ref(),
        "900x700".as_ref(),
    ]));
    let (w, h, px) = decode(&out);
    assert_eq!((w, h), (900, 700));
    let at = |x: u32, y: u32| {
        let i = 3 * (y * w + x) as usize;
        (px[i], px[i + 1], px[i + 2])
    };
    // The title's line (the top 24 px, left half): dark text pixels on white.
    let dark = (0..24)
        .flat_map(|y| (0..w / 2).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let (r, g, b) = at(x, y);
            u32::from(r) + u32::from(g) + u32::from(b) < 3 * 100
        })
        .count();
    assert!(dark > 100, "title pixels: {dark}");
    // The blue (style: 31, 119, 180) of f_e, x and k_hat_e below the header: their
    // curves (f_e is partly under f_d, at the same 10 N), beyond the legends' swatches.
    let blue = (50..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| at(x, y) == (31, 119, 180))
        .count();
    assert!(blue > 500, "curve pixels: {blue}");
}

#[test]
fn a_task_run_gets_its_force_error_map() {
    // Two passes along a 40 mm line, the error 0.2 N on the first and 1 N on the second.
    let cycles: Vec<Cycle> = (0..800)
        .map(|i| Cycle {
            n: i,
            t_s: i as f64 * 0.005,
            task: TaskState::Running,
            pass: 1 + (i / 400) as u32,
            phase: Phase::Tracking,
            lateral_x_m: (i % 400) as f64 * 0.0001,
            f_d_n: 10.0,
            f_e_n: if i < 400 { 9.8 } else { 9.0 },
            e_f_n: if i < 400 { -0.2 } else { -1.0 },
            ..Cycle::default()
        })
        .collect();
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("passes.mcap");
    hand_task_log(&log, None, &cycles);
    let out = tmp.path().join("map.svg");
    ok(&plot(&[
        log.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--signals".as_ref(),
        "task,f_e_n".as_ref(),
    ]));
    let svg = std::fs::read_to_string(&out).unwrap();
    let t = texts(&svg);
    for s in ["lateral x, m", "lateral y, m", "mean |e_f|, N"] {
        assert!(t.iter().any(|x| x == s), "{s}: {t:?}");
    }
    assert!(t.iter().any(|x| x.starts_with("task: logged positions")), "{t:?}");
    // Each cell's mean |e_f| is (0.2 + 1) / 2 = 0.6 N (both passes over the same line):
    // the scale's top is that value (the band, 5 % of 10 N, is less).
    assert!(t.iter().any(|x| x == "0.6"), "{t:?}");
}
