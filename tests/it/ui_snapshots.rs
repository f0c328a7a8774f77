//! Whole screens of the console, as an operator sees them, for each phase, a fault and
//! the overlays, at 80×24 and 160×48. Built from synthetic runs (tests/common_ui), so
//! they are the same on every machine. Review a changed snapshot before accepting it.

use crate::common_ui;

use common_ui::{app, Story};
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use saac_console::ui::keymap;
use saac_console::ui::phase::ShownPhase;
use saac_console::ui::App;

fn screen(app: &App, w: u16, h: u16) -> TestBackend {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| f.render_widget(app, f.area())).unwrap();
    t.backend().clone()
}

fn press(app: &mut App, code: KeyCode) {
    let a = keymap::action(app.context(), KeyEvent::new(code, KeyModifiers::NONE)).unwrap();
    app.update(a);
}

/// The app at each phase, with the phase it must show.
fn phases() -> Vec<(&'static str, App, ShownPhase)> {
    vec![
        ("free", app(Story::Track, 1.3), ShownPhase::Free),
        ("contact", app(Story::Track, 1.9), ShownPhase::Contact),
        ("tracking", app(Story::Track, 12.0), ShownPhase::Tracking),
        ("hold", app(Story::Hold, 13.0), ShownPhase::Hold),
        ("retract", app(Story::Retract, 14.0), ShownPhase::Retract),
        ("fault", app(Story::Fault, 11.0), ShownPhase::Fault),
    ]
}

#[test]
fn each_phase_at_both_sizes() {
    for (name, app, want) in phases() {
        assert_eq!(app.shown_phase(), Some(want), "{name}");
        for (w, h) in [(80, 24), (160, 48)] {
            let shot = screen(&app, w, h);
            // The word is on screen, not only in the big letters.
            assert!(format!("{shot}").contains(want.label()), "{name} {w}x{h}");
            insta::assert_snapshot!(format!("{name}_{w}x{h}"), shot);
        }
    }
}

#[test]
fn help_overlay_at_both_sizes() {
    let mut a = app(Story::Track, 12.0);
    press(&mut a, KeyCode::Char('?'));
    for (w, h) in [(80, 24), (160, 48)] {
        let shot = screen(&a, w, h);
        assert!(format!("{shot}").contains("E-stop: hold at once"));
        insta::assert_snapshot!(format!("help_{w}x{h}"), shot);
    }
}

#[test]
fn gain_editor_refuses_a_bad_value() {
    let mut a = app(Story::Track, 12.0);
    press(&mut a, KeyCode::Char('g'));
    // m = 0: the admittance divides by m.
    press(&mut a, KeyCode::Char('0'));
    press(&mut a, KeyCode::Enter);
    assert!(a.take_commands().is_empty(), "a refused gain is not sent");
    let shot = screen(&a, 80, 24);
    assert!(format!("{shot}").contains("refused"));
    insta::assert_snapshot!("gain_editor_refused_80x24", shot);
}

#[test]
fn quit_in_contact_asks_first() {
    let mut a = app(Story::Track, 12.0);
    press(&mut a, KeyCode::Char('q'));
    assert!(a.take_commands().is_empty(), "nothing is sent before the answer");
    insta::assert_snapshot!("quit_confirm_80x24", screen(&a, 80, 24));
}

#[test]
fn force_entry() {
    let mut a = app(Story::Track, 12.0);
    press(&mut a, KeyCode::Char('f'));
    for c in "12.5".chars() {
        press(&mut a, KeyCode::Char(c));
    }
    insta::assert_snapshot!("fd_entry_80x24", screen(&a, 80, 24));
}

#[test]
fn any_size_draws_without_panicking() {
    let mut a = app(Story::Fault, 11.0);
    for (w, h) in [
        (1, 1),
        (2, 3),
        (10, 4),
        (20, 8),
        (59, 14),
        (60, 15),
        (79, 23),
        (119, 30),
        (240, 70),
    ] {
        screen(&a, w, h);
    }
    press(&mut a, KeyCode::Char('g'));
    for (w, h) in [(1, 1), (20, 8), (60, 15)] {
        screen(&a, w, h);
    }
}

#[test]
fn a_task_under_way_at_both_sizes() {
    // Tracking from 2.7 s: pass 1 (60 mm, 6.2 s), a step-over (1.2 s), and by 14.5 s the
    // tool is on pass 2, past the patch.
    let a = common_ui::task_app(14.5);
    for (w, h) in [(80, 24), (160, 48)] {
        let shot = screen(&a, w, h);
        let text = format!("{shot}");
        for want in [
            "task: raster-soft-patch",
            "running",
            "pass 2/3",
            "path (top view)",
            "◆",
            "/200 mm",
        ] {
            assert!(text.contains(want), "{want:?} missing at {w}x{h}:\n{text}");
        }
        // The patch's error shows as near and out of band, the steel as in band.
        for level in ['▒', '▓', '█'] {
            assert!(text.contains(level), "{level} missing at {w}x{h}:\n{text}");
        }
        insta::assert_snapshot!(format!("task_running_{w}x{h}"), shot);
    }
}

#[test]
fn a_task_before_start_and_paused_by_the_operator() {
    let a = common_ui::task_app(0.5);
    let shot = format!("{}", screen(&a, 80, 24));
    assert!(
        shot.contains("ready: s starts") && shot.contains("0/200 mm"),
        "{shot}"
    );
    let mut a2 = common_ui::task_app(8.0);
    press(&mut a2, KeyCode::Char('P'));
    assert_eq!(
        a2.take_commands(),
        vec![saac_console::engine::Command::Task(
            saac_console::engine::task_runner::TaskCommand::Pause
        )]
    );
    let shot = screen(&a2, 80, 24);
    assert!(format!("{shot}").contains("task: pause"), "{shot}");
    insta::assert_snapshot!("task_pause_sent_80x24", shot);
    // P again resumes; N skips; X aborts.
    press(&mut a2, KeyCode::Char('P'));
    press(&mut a2, KeyCode::Char('N'));
    press(&mut a2, KeyCode::Char('X'));
    use saac_console::engine::task_runner::TaskCommand as T;
    assert_eq!(
        a2.take_commands(),
        [T::Resume, T::Skip, T::Abort].map(saac_console::engine::Command::Task)
    );
    // Without a task the keys say so and send nothing.
    let mut plain = app(Story::Track, 12.0);
    press(&mut plain, KeyCode::Char('X'));
    assert!(plain.take_commands().is_empty());
    assert!(format!("{}", screen(&plain, 160, 48)).contains("no task loaded"));
}

#[test]
fn refused_real_time_shows_in_the_status_bar_with_its_fix() {
    use saac_console::engine::Record;
    use saac_console::event::{Event, EventKind};
    use saac_console::rt;
    // The OS here grants real time, so the refusal is simulated: the loop's own warnings.
    let mut a = app(Story::Track, 12.0);
    for w in [rt::FIFO_REFUSED, rt::LOCK_REFUSED] {
        a.ingest(&Record::Event {
            event: Event {
                t_s: 0.0,
                kind: EventKind::Warning(w),
            },
            log_time_ns: 0,
        });
    }
    for (w, h) in [(80, 24), (160, 48)] {
        let shot = screen(&a, w, h);
        let text = format!("{shot}");
        assert!(
            text.contains("real-time refused: SCHED_FIFO, mlockall"),
            "{w}x{h}"
        );
        assert!(
            text.contains("fix: setcap cap_sys_nice,cap_ipc_lock+ep saac, or rtprio/memlock in limits.conf"),
            "{text}"
        );
        insta::assert_snapshot!(format!("rt_refused_{w}x{h}"), shot);
    }
    // Without a refusal the bar keeps its two lines.
    let plain = format!("{}", screen(&app(Story::Track, 12.0), 160, 48));
    assert!(!plain.contains("real-time refused"));
}

/// Every shipped profile's status line fits 80 columns with f_d and the phase whole: the
/// other cells give way (the netft cabinet's address and F/T cell used to push f_d off).
#[test]
fn the_status_line_of_every_shipped_profile_keeps_f_d_and_the_phase_at_80_columns() {
    use saac_console::device::LinkStatus;
    use saac_console::engine::Record;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    assert!(paths.len() >= 19, "{paths:?}");
    for path in paths {
        let (p, _) = saac_console::profile::load(&path).unwrap();
        let info = saac_console::cell::open::info(&p);
        let log = format!("logs/20260101T120000Z-{}-saac.mcap", p.name);
        let cfg = saac_console::ui::AppConfig::from_profile(&p, &info.label(), Some(log));
        let mut a = App::new(cfg);
        for mut r in common_ui::records(Story::Track, 12.0) {
            // The widest case: a streaming sensor's cell on every profile.
            if let Record::Cycle { cycle: c, .. } = &mut r {
                c.sensor_rate_hz = 7000.0;
                c.sensor_age_us = 1234.0;
                c.sensor_lost = 12;
            }
            a.ingest(&r);
        }
        if !p.cell.is_sim() {
            a.set_link(LinkStatus::ServoOn);
        }
        let shot = format!("{}", screen(&a, 80, 24));
        // The status bar's first line is the one above its log and faults line.
        let lines: Vec<&str> = shot.lines().collect();
        let second = lines
            .iter()
            .position(|l| l.contains("│ faults"))
            .unwrap_or_else(|| panic!("{}: no status bar in\n{shot}", p.name));
        let line = lines[second - 1];
        // The synthetic run tracks 10 N; the target is the profile's f_d.
        let f_d = format!("f_d 10.0→{:.1} N", p.set_point.f_d_n);
        assert!(line.contains(&f_d), "{}: {line}", p.name);
        assert!(line.contains("TRACKING"), "{}: {line}", p.name);
    }
}
