//! The console's CiA 402 master against the emulated drives on an in-process bus: the
//! SDO set-up refuses a drive whose identity, modes or PDO mapping is not what the console
//! decodes (the test edits the emulator's object dictionary as a commissioning tool
//! leaves it, over the console's NMT reset); SYNC
//! without the counter is answered every period; the drives are enabled only on Start,
//! one transition a SYNC, without a jump, quick-stop on a fault hold, and a drive that
//! faults is a fault (tests/it/can_enable_steps.rs: the steps, their timeout, a drop-out).

use std::path::Path;

use saac_console::backend::Backend;
use saac_console::can::emulator::{self, Cell};
use saac_console::can::transport::inproc::{self, InprocEnd};
use saac_console::cell::open_can::CanCell;
use saac_console::cycle::{Faults, Mode};
use saac_console::device::LinkStatus;
use saac_console::event::EventKind;
use saac_console::profile::{self, Profile};

fn profile(extra_can: &str) -> Profile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"");
    let text = if text.contains("protocol = \"cia402\"") {
        text
    } else {
        text.replacen("[can]\n", "[can]\nprotocol = \"cia402\"\n", 1)
    };
    let text = text.replacen("[can]\n", &format!("[can]\n{extra_can}"), 1);
    profile::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// The console's master on a cell whose drives `edit` changed first.
fn connect_to(p: &Profile, edit: impl FnOnce(&mut Cell)) -> Result<CanCell<InprocEnd>, String> {
    let (console, mut end) = inproc::pair();
    let mut cell = Cell::new(p).unwrap();
    edit(&mut cell);
    std::thread::spawn(move || emulator::serve(&mut end, &mut cell, &|| false));
    saac_console::cell::open_can::connect(console, p, true)
}

fn refused(edit: impl FnOnce(&mut Cell)) -> String {
    match connect_to(&profile(""), edit) {
        Ok(_) => panic!("connected to a drive it should refuse"),
        Err(e) => e,
    }
}

#[test]
fn a_drive_that_maps_another_tpdo_is_refused_by_name() {
    let e = refused(|c| {
        // Joint 3's TPDO1: statusword, then velocity (0x606C) instead of the position.
        assert!(c.drive_mut(2).unwrap().configure(0x1A00, 2, 0x606C_0020));
    });
    assert!(e.contains("joint 3 (node 3)"), "{e}");
    assert!(
        e.contains("TPDO1 maps 0x6041.0 (16 bits), 0x606c.0 (32 bits)"),
        "{e}"
    );
    assert!(e.contains("0x6064.0 (32 bits)"), "{e}");
}

#[test]
fn a_drive_with_a_slow_tpdo_or_a_short_rpdo_is_refused() {
    let e = refused(|c| {
        assert!(c.drive_mut(0).unwrap().configure(0x1800, 2, 2));
    });
    assert!(e.contains("TPDO1 transmission type (0x1800.2) is 2"), "{e}");
    let e = refused(|c| {
        assert!(c.drive_mut(5).unwrap().configure(0x1600, 0, 1));
    });
    assert!(
        e.contains("joint 6") && e.contains("RPDO1 maps 0x6040.0 (16 bits) (0x1600);"),
        "{e}"
    );
}

#[test]
fn a_drive_without_csp_or_of_another_profile_is_refused() {
    let e = refused(|c| {
        // Profile position (bit 0) only.
        assert!(c.drive_mut(1).unwrap().configure(0x6502, 0, 0x01));
    });
    assert!(
        e.contains("joint 2") && e.contains("lack cyclic synchronous position"),
        "{e}"
    );
    let e = refused(|c| {
        // CiA 401 (I/O module), not a drive.
        assert!(c.drive_mut(4).unwrap().configure(0x1000, 0, 0x0000_0191));
    });
    assert!(e.contains("device type (0x1000) is 0x00000191"), "{e}");
    // And the profile's product code against the drive's.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/aubo-i5-emulated.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("transport = \"socketcand\"", "transport = \"inproc\"")
        .replace("product_code = 0x5AAC0402", "product_code = 0x12345678");
    let p = profile::parse(&text, &path).unwrap();
    let e = connect_to(&p, |_| {}).err().expect("refused");
    assert!(e.contains("product code (0x1018.2) is 0x5aac0402"), "{e}");
}

#[test]
fn sync_without_the_counter_is_answered_every_period_and_with_it_too() {
    for extra in ["", "sync_counter = true\n"] {
        let p = profile(extra);
        let mut b = connect_to(&p, |_| {}).unwrap();
        for n in 0..200 {
            let fb = b.read().unwrap();
            assert!(fb.is_some(), "{extra:?}: period {n} unanswered");
            b.write(p.start.x_m).unwrap();
        }
        assert_eq!(b.take_faults(), Faults::NONE, "{extra:?}");
        assert_eq!(b.arm_device().stale_frames(), 0);
    }
}

#[test]
fn the_drives_are_enabled_on_start_only_and_quick_stop_on_a_fault_hold() {
    let p = profile("");
    let mut b = connect_to(&p, |_| {}).unwrap();
    let period = |b: &mut CanCell<InprocEnd>| {
        b.read().unwrap();
        b.write(p.start.x_m).unwrap();
    };
    b.mode(Mode::Idle, false);
    for _ in 0..5 {
        period(&mut b);
    }
    assert_eq!(b.link(), Some(LinkStatus::Ready), "not enabled before Start");
    b.mode(Mode::Run, false);
    // Shutdown, switch on, enable operation, one a SYNC: in operation at the third SYNC
    // after Start, seen in the fourth period's answers.
    for _ in 0..3 {
        period(&mut b);
        assert_eq!(b.link(), Some(LinkStatus::Ready));
    }
    period(&mut b);
    assert_eq!(b.link(), Some(LinkStatus::ServoOn), "enabled");
    assert!(b.take_faults().is_empty());
    b.mode(Mode::Hold, true);
    period(&mut b);
    period(&mut b);
    assert_eq!(b.link(), Some(LinkStatus::Ready), "quick stop");
    assert!(b.take_faults().is_empty(), "a commanded quick stop is no fault");
}

#[test]
fn a_drive_that_faults_is_a_node_fault_and_its_emcy_too() {
    let p = profile("");
    // Joint 2 takes no target step (0x2001 = 0): its first move faults it (EMCY 0xFF01).
    let mut b = connect_to(&p, |c| {
        assert!(c.drive_mut(1).unwrap().configure(0x2001, 0, 0));
    })
    .unwrap();
    b.mode(Mode::Run, false);
    let mut seen = Faults::NONE;
    let mut emcy = Vec::new();
    for n in 0..10 {
        b.read().unwrap();
        seen.insert(b.take_faults());
        while let Some(e) = b.take_emcy() {
            emcy.push(e);
        }
        b.write(p.start.x_m - 1e-4 * f64::from(n)).unwrap();
    }
    assert!(seen.contains(Faults::NODE_FAULT), "{seen:?}");
    // Its EMCY, for the log: node 2, code 0xFF01, the generic error bit.
    assert_eq!(
        emcy,
        vec![EventKind::Emcy {
            node: 2,
            code: 0xFF01,
            register: 0x01
        }]
    );
    let text = saac_console::event::Event {
        t_s: 0.0,
        kind: emcy[0],
    }
    .message();
    assert_eq!(text, "emcy node 2 code 0xff01 register 0x01");
    assert_eq!(b.link(), Some(LinkStatus::Ready), "no longer all enabled");
}

#[test]
fn a_console_that_goes_silent_stops_the_drives() {
    let p = profile("");
    let mut b = connect_to(&p, |_| {}).unwrap();
    b.mode(Mode::Run, false);
    for _ in 0..40 {
        b.read().unwrap();
        b.write(p.start.x_m).unwrap();
    }
    assert_eq!(b.link(), Some(LinkStatus::ServoOn));
    assert!(b.take_faults().is_empty(), "its heartbeat keeps them going");
    while b.take_emcy().is_some() {}
    // The control thread stops for longer than heartbeat_timeout_s (0.35 s): each drive
    // misses its SYNC (ten cycles of 0x1006, 50 ms: EMCY 0x8100, FAULT, its servo stops),
    // then its consumed heartbeat (0x1016: EMCY 0x8130).
    std::thread::sleep(std::time::Duration::from_millis(600));
    b.read().unwrap();
    assert!(b.take_faults().contains(Faults::NODE_FAULT));
    let mut codes = Vec::new();
    while let Some(EventKind::Emcy { node, code, .. }) = b.take_emcy() {
        codes.push((node, code));
    }
    let sync_lost: Vec<(u8, u16)> = (1..=6).map(|n| (n, 0x8100)).collect();
    assert_eq!(codes[..6], sync_lost[..], "{codes:x?}");
    // Eight are held for the log between periods; the heartbeat's follow.
    assert!(codes[6..].iter().all(|(_, c)| *c == 0x8130), "{codes:x?}");
    assert_eq!(b.link(), Some(LinkStatus::Ready));
}

#[test]
fn the_f_t_node_is_checked_by_sdo_too() {
    // Its second TPDO with Fz as 16 bits: not what the frames carry.
    let e = refused(|c| {
        assert!(c.sensor_dictionary_mut().set(0x1A01, 1, 0x2100_0310));
    });
    assert!(
        e.contains("the F/T sensor (node 16): TPDO2 maps 0x2100.3 (16 bits)"),
        "{e}"
    );
    assert!(
        e.contains("the console decodes 0x2100.3 (24 bits), 0x2100.4 (24 bits)"),
        "{e}"
    );
    let e = refused(|c| {
        assert!(c.sensor_dictionary_mut().set(0x1000, 0, 0x0002_0192));
    });
    assert!(e.contains("CiA 404 measuring device"), "{e}");
}
