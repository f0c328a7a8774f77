//! Whole screens of the console, as an operator sees them, for each phase, a fault and
//! the overlays, at 80×24 and 160×48. Built from synthetic runs (tests/common_ui), so
//! they are the same on every machine. Review a changed snapshot before accepting it.

mod common_ui;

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
