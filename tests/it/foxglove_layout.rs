//! The shipped Foxglove layout (`docs/foxglove/saac.json`) is valid JSON, its panel tree and
//! its panel configs agree, and every message path it names is a topic and field of a real
//! log: a task run's log, read back with the mcap crate's own reader (not saac's). The arm's
//! panels (joints and their targets, the tool tip, its tilt, a transit) read numbers from an
//! emulated arm's log.

use crate::common_arms;
use crate::common_cli;

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use common_arms::{Arm, Cell};
use common_cli::saac;
use serde_json::Value;

fn layout() -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/foxglove/saac.json");
    let text = std::fs::read_to_string(&path).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The panel ids at the leaves of the layout's split tree.
fn leaves(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(split) => {
            let dir = split["direction"].as_str().unwrap();
            assert!(dir == "row" || dir == "column", "split direction {dir}");
            leaves(&split["first"], out);
            leaves(&split["second"], out);
        }
        other => panic!("not a split or a panel id: {other}"),
    }
}

/// A message path the layout names, with the kind of panel that reads it.
#[derive(Debug)]
struct Named {
    panel: String,
    path: String,
}

fn named_paths(layout: &Value) -> Vec<Named> {
    let mut out = Vec::new();
    for (id, cfg) in layout["configById"].as_object().unwrap() {
        let kind = id.split('!').next().unwrap();
        let mut push = |p: &Value| {
            out.push(Named {
                panel: kind.to_string(),
                path: p.as_str().unwrap().to_string(),
            })
        };
        match kind {
            "Plot" | "StateTransitions" => {
                for p in cfg["paths"].as_array().unwrap() {
                    push(&p["value"]);
                }
                if let Some(x) = cfg.get("xAxisPath") {
                    push(&x["value"]);
                }
            }
            "RosOut" => push(&cfg["topicToRender"]),
            other => panic!("panel {id}: a kind this test does not know ({other})"),
        }
    }
    out
}

/// Topic → (schema name, the field names of its JSON schema), and topic → one message.
struct LogShape {
    schemas: BTreeMap<String, (String, BTreeSet<String>)>,
    samples: BTreeMap<String, Value>,
}

fn log_shape(bytes: &[u8]) -> LogShape {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut schemas = BTreeMap::new();
    for c in summary.channels.values() {
        let s = c.schema.as_ref().unwrap();
        let fields: BTreeSet<String> = match serde_json::from_slice::<Value>(&s.data) {
            Ok(v) => v["properties"]
                .as_object()
                .map(|p| p.keys().cloned().collect())
                .unwrap_or_default(),
            Err(_) => BTreeSet::new(),
        };
        schemas.insert(c.topic.clone(), (s.name.clone(), fields));
    }
    let mut samples = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        samples
            .entry(m.channel.topic.clone())
            .or_insert_with(|| serde_json::from_slice(&m.data).unwrap());
    }
    LogShape { schemas, samples }
}

#[test]
fn the_layout_is_valid_json_and_its_tree_names_exactly_its_panels() {
    let l = layout();
    let mut ids = Vec::new();
    leaves(&l["layout"], &mut ids);
    let in_tree: BTreeSet<_> = ids.iter().cloned().collect();
    assert_eq!(in_tree.len(), ids.len(), "a panel twice in the tree: {ids:?}");
    let configured: BTreeSet<_> = l["configById"].as_object().unwrap().keys().cloned().collect();
    assert_eq!(in_tree, configured);
    // What the issue asks for: force, position and estimate plots, the state transitions, the
    // event log and the task's lateral position.
    let kinds: Vec<_> = ids.iter().map(|i| i.split('!').next().unwrap()).collect();
    assert!(kinds.iter().filter(|k| **k == "Plot").count() >= 4);
    assert!(kinds.contains(&"StateTransitions") && kinds.contains(&"RosOut"));
    let paths: Vec<_> = named_paths(&l).into_iter().map(|n| n.path).collect();
    for p in [
        "/saac/cycle.f_e_n",
        "/saac/cycle.f_d_n",
        "/saac/cycle.x_c_m",
        "/saac/cycle.k_hat_n_per_m",
        "/saac/cycle.x_hat_m",
        "/saac/cycle.phase",
        "/saac/cycle.mode",
        "/saac/cycle.controller",
        "/saac/event",
        "/saac/cycle.lateral_x_m",
        "/saac/cycle.lateral_y_m",
    ] {
        assert!(paths.iter().any(|q| q == p), "the layout does not show {p}");
    }
    // An arm's fields: every joint measured and its target, the tool tip, its tilt and a
    // transit's progress.
    for f in arm_fields() {
        let p = format!("/saac/cycle.{f}");
        assert!(paths.contains(&p), "the layout does not show {p}");
    }
}

/// The arm's fields of `/saac/cycle` (NaN on the simulator).
fn arm_fields() -> Vec<String> {
    let mut f: Vec<String> = (1..=6)
        .flat_map(|j| [format!("q{j}_rad"), format!("q{j}_cmd_rad")])
        .collect();
    f.extend(["tip_x_m", "tip_y_m", "tip_z_m", "tilt_rad", "transit"].map(String::from));
    f
}

/// On an arm (the emulated ARCS cabinet, a task run at fast pace in lockstep), the arm
/// panels' paths are fields of the log's schema and carry numbers: each one is finite in
/// some message, and the joints are not a constant.
#[test]
fn the_arm_panels_read_numbers_from_an_arms_log() {
    let _slot = crate::realtime::slot();
    let dir = tempfile::tempdir().unwrap();
    let cell = Cell::new(dir.path(), Arm::Arcs, "soft-patch.toml", "");
    let run = cell.run_emulated("line-soft-patch.toml");
    let bytes = std::fs::read(&run.log).unwrap();
    let shape = log_shape(&bytes);
    let (_, fields) = &shape.schemas["/saac/cycle"];
    let layout_paths: Vec<String> = named_paths(&layout()).into_iter().map(|n| n.path).collect();
    let mut finite: BTreeMap<String, BTreeSet<i64>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/saac/cycle" {
            continue;
        }
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        for f in arm_fields() {
            if let Some(x) = v[&f].as_f64() {
                finite.entry(f).or_default().insert((x * 1e6) as i64);
            }
        }
    }
    for f in arm_fields() {
        assert!(fields.contains(&f), "the log's schema has no {f}");
        assert!(layout_paths.contains(&format!("/saac/cycle.{f}")));
        let seen = finite.get(&f).map_or(0, BTreeSet::len);
        assert!(seen > 0, "{f}: never a number in the arm's log");
    }
    // The joints moved (the task's transit and path), and so did their targets.
    for f in ["q1_rad", "q2_cmd_rad", "tip_x_m"] {
        assert!(finite[f].len() > 10, "{f} took {} values", finite[f].len());
    }
}

#[test]
fn every_path_of_the_layout_is_a_topic_and_field_of_a_task_runs_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("task.mcap");
    let out = saac(&[
        "run",
        "--headless",
        "--profile",
        "profiles/soft-patch.toml",
        "--task",
        "profiles/tasks/line-soft-patch.toml",
        "--log",
        log.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let shape = log_shape(&std::fs::read(&log).unwrap());

    let named = named_paths(&layout());
    assert!(!named.is_empty());
    for n in &named {
        let (topic, field) = match n.path.split_once('.') {
            Some((t, f)) => (t, Some(f)),
            None => (n.path.as_str(), None),
        };
        let (schema, fields) = shape
            .schemas
            .get(topic)
            .unwrap_or_else(|| panic!("{}: no topic {topic} in the log", n.panel));
        let sample = &shape.samples[topic];
        match (n.panel.as_str(), field) {
            ("RosOut", None) => {
                // Foxglove's log panel reads foxglove.Log messages.
                assert_eq!(schema, "foxglove.Log");
                assert!(sample["message"].is_string() && sample["level"].is_number());
            }
            (panel, Some(f)) => {
                assert!(fields.contains(f), "{panel}: {topic} has no field {f}");
                let v = &sample[f];
                if panel == "Plot" {
                    // A number, or the log's spelling of a non-finite one.
                    assert!(
                        v.is_number() || ["NaN", "inf", "-inf"].contains(&v.as_str().unwrap_or("")),
                        "{f} is not a number: {v}"
                    );
                } else {
                    assert!(v.is_string(), "a state panel's {f} is not a name: {v}");
                }
            }
            (panel, None) => panic!("{panel} names a whole topic: {}", n.path),
        }
    }
    // The lateral set-point is not a constant in a task run: the XY panel draws a path.
    let mut xs = BTreeSet::new();
    for m in mcap::MessageStream::new(&std::fs::read(&log).unwrap()).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/saac/cycle" {
            let v: Value = serde_json::from_slice(&m.data).unwrap();
            if let Some(x) = v["lateral_x_m"].as_f64() {
                xs.insert((x * 1e6) as i64);
            }
        }
    }
    assert!(xs.len() > 10, "lateral x took {} values", xs.len());
}
