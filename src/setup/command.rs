//! `saac cell jog | probe | teach-frame`: the headless forms of setting the cell up, each
//! with a text or JSON result. Bad arguments are refused before the arm moves (exit 2);
//! a move the cell refuses, or a touch-off that finds nothing, stops where the arm is
//! (exit 1).

use std::path::{Path, PathBuf};

use serde_json::json;

use super::cell_common::{load, open, print, runtime, usage, CmdError};
use super::plane::{self, FittedFrame};
use super::session::{mm3, Session, Touch};
use crate::cli::{CellArgs, CellCmd, FrameArg};
use crate::profile::frame_file::FrameFile;
use crate::profile::truth::parse_numbers;
use crate::profile::Profile;

/// The longest jog step and probe range the commands take, mm.
const MAX_STEP_MM: f64 = 100.0;
const MAX_RANGE_MM: f64 = 200.0;

pub fn run(c: CellCmd) -> Result<(), CmdError> {
    match c {
        CellCmd::Jog { cell, by, frame } => jog(&cell, &by, frame),
        CellCmd::Probe { cell, range } => probe(&cell, range),
        CellCmd::Payload { cell, out, force } => super::identify::payload(&cell, out, force),
        CellCmd::TeachFrame {
            cell,
            at,
            out,
            force,
            range,
        } => teach(&cell, &at, out, force, range),
    }
}

/// A probe range in mm (the profile's by default), as metres.
fn range_m(p: &Profile, range_mm: Option<f64>) -> Result<f64, CmdError> {
    match range_mm {
        None => Ok(p.setup.probe_range_m),
        Some(r) if r.is_finite() && r > 0.0 && r <= MAX_RANGE_MM => Ok(r * 1e-3),
        Some(r) => Err(usage(format!(
            "--range {r}: a probe range is a number of mm above 0 and at most {MAX_RANGE_MM}"
        ))),
    }
}

fn jog(c: &CellArgs, by: &str, frame: FrameArg) -> Result<(), CmdError> {
    let d_mm = parse_numbers::<3>(by, "--by").map_err(usage)?;
    let len = d_mm.iter().map(|v| v * v).sum::<f64>().sqrt();
    if len == 0.0 || len > MAX_STEP_MM {
        return Err(usage(format!(
            "--by {by}: a jog step is longer than 0 and at most {MAX_STEP_MM} mm ({len:.3} mm given)"
        )));
    }
    let p = load(c)?;
    let mut s = open(c, &p)?;
    let d_m = d_mm.map(|v| v * 1e-3);
    let d_work = match frame {
        FrameArg::Work => d_m,
        FrameArg::Base => s.base_to_work(d_m),
    };
    let from = s.command_m();
    let to = [from[0] + d_work[0], from[1] + d_work[1], from[2] + d_work[2]];
    let moved = s
        .check_line(to)
        .and_then(|()| s.move_to(to, p.setup.jog_limits()));
    let tip = s.tip_m();
    let base = s.tip_base_m();
    s.close();
    moved.map_err(|e| runtime(format!("jog refused: {e}")))?;
    let text = format!(
        "jogged by ({}) mm in the {} frame: the tool at ({}) in the work frame, ({}) in the base frame",
        d_mm.map(|v| format!("{v}")).join(", "),
        frame_name(frame),
        mm3(tip),
        mm3(base)
    );
    let v = json!({"command": "jog", "frame": frame_name(frame), "by_mm": d_mm,
        "from_m": from, "to_m": to, "tip_m": tip, "tip_base_m": base});
    print(c, &text, v);
    Ok(())
}

fn frame_name(f: FrameArg) -> &'static str {
    match f {
        FrameArg::Work => "work",
        FrameArg::Base => "base",
    }
}

fn probe(c: &CellArgs, range_mm: Option<f64>) -> Result<(), CmdError> {
    let p = load(c)?;
    let range = range_m(&p, range_mm)?;
    let mut s = open(c, &p)?;
    let touch = s.touch_off(p.setup.probe(p.control.period_s, range));
    let tip = s.tip_m();
    s.close();
    match touch.map_err(|e| runtime(format!("touch-off stopped: {e}")))? {
        Touch::NoContact { range_m } => Err(runtime(format!(
            "no contact within {:.1} mm: stopped there, the tool at ({}) in the work frame",
            range_m * 1e3,
            mm3(tip)
        ))),
        Touch::Contact {
            result,
            base_m,
            lateral_m,
        } => {
            let text = format!(
                "contact at ({}) in the base frame, {:.3} mm above the work frame's origin at ({:.2}, {:.2}) mm; \
                 overtravel {:.3} mm past the {} N threshold; stiffness {:.0} N/m; backed off to ({})",
                mm3(base_m),
                result.contact_x_m * 1e3,
                lateral_m[0] * 1e3,
                lateral_m[1] * 1e3,
                result.overtravel_m * 1e3,
                p.setup.probe_force_n,
                result.stiffness_n_per_m,
                mm3(tip)
            );
            let v = json!({"command": "probe", "contact_base_m": base_m,
                "contact_x_m": result.contact_x_m, "lateral_m": lateral_m,
                "threshold_x_m": result.threshold_x_m, "overtravel_m": result.overtravel_m,
                "stiffness_n_per_m": result.stiffness_n_per_m, "probe_force_n": p.setup.probe_force_n,
                "tip_m": tip});
            print(c, &text, v);
            Ok(())
        }
    }
}

/// The `--at` points, mm, as work-frame lateral points in metres.
fn points(at: &[String]) -> Result<Vec<[f64; 2]>, CmdError> {
    at.iter()
        .map(|s| {
            parse_numbers::<2>(s, "--at")
                .map(|[x, y]| [x * 1e-3, y * 1e-3])
                .map_err(usage)
        })
        .collect()
}

/// Where the frame goes: `--out`, or `frames/<profile name>.toml` beside the profile.
fn out_path(c: &CellArgs, p: &Profile, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| {
        c.profile
            .parent()
            .unwrap_or(Path::new("."))
            .join("frames")
            .join(format!("{}.toml", p.name))
    })
}

fn teach(
    c: &CellArgs,
    at: &[String],
    out: Option<PathBuf>,
    force: bool,
    range_mm: Option<f64>,
) -> Result<(), CmdError> {
    let pts = points(at)?;
    // The points the operator named must fix a frame before the arm goes to them.
    let nominal: Vec<[f64; 3]> = pts.iter().map(|[x, y]| [*x, *y, 0.0]).collect();
    plane::fit(&nominal, &nalgebra::Vector3::z()).map_err(|e| usage(format!("--at: {e}")))?;
    let p = load(c)?;
    let range = range_m(&p, range_mm)?;
    let path = out_path(c, &p, out);
    if path.exists() && !force {
        return Err(usage(format!(
            "{}: the frame file exists; give --force to replace it",
            path.display()
        )));
    }
    let mut s = open(c, &p)?;
    let touched = touch_each(&mut s, &p, &pts, range);
    let up = s.work_frame().axis();
    s.close();
    let touched = touched?;
    let f = plane::fit(&touched, &up).map_err(|e| runtime(format!("the touched points: {e}")))?;
    write_frame(&path, &p, &f, &touched)?;
    report_frame(c, &path, &f, &touched);
    Ok(())
}

/// Over each point at the tool's height, a touch-off, and back up.
fn touch_each(s: &mut Session, p: &Profile, pts: &[[f64; 2]], range: f64) -> Result<Vec<[f64; 3]>, CmdError> {
    let h = s.command_m()[2];
    let probe = p.setup.probe(p.control.period_s, range);
    let mut touched = Vec::with_capacity(pts.len());
    for (i, [x, y]) in pts.iter().enumerate() {
        let over = [*x, *y, h];
        let go = s
            .check_line(over)
            .and_then(|()| s.move_to(over, p.setup.jog_limits()));
        go.map_err(|e| runtime(format!("point {}: {e}", i + 1)))?;
        match s
            .touch_off(probe)
            .map_err(|e| runtime(format!("point {}: {e}", i + 1)))?
        {
            Touch::Contact { base_m, .. } => touched.push(base_m),
            Touch::NoContact { range_m } => {
                return Err(runtime(format!(
                    "point {}: no contact within {:.1} mm: stopped there",
                    i + 1,
                    range_m * 1e3
                )))
            }
        }
        s.move_to(over, p.setup.jog_limits())
            .map_err(|e| runtime(format!("point {}: {e}", i + 1)))?;
    }
    Ok(touched)
}

fn write_frame(path: &Path, p: &Profile, f: &FittedFrame, touched: &[[f64; 3]]) -> Result<(), CmdError> {
    let file = FrameFile::taught(f.origin_m, &f.rotation, touched, &f.residuals_m);
    let header = format!(
        "The part's frame, taught by `saac cell teach-frame` on profile {:?} ({} points).\n\
         The origin is on the part's surface at the first point, x towards the second, z the part's normal.\n\
         A profile takes it with [arm] work_frame = \"frames/{}\".",
        p.name,
        touched.len(),
        path.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    );
    file.write(path, &header).map_err(runtime)
}

fn report_frame(c: &CellArgs, path: &Path, f: &FittedFrame, touched: &[[f64; 3]]) {
    let [r, pi, y] = f.rpy_rad().map(f64::to_degrees);
    let residuals: Vec<String> = f.residuals_m.iter().map(|v| format!("{:.3}", v * 1e3)).collect();
    let text = format!(
        "frame: origin ({}) in the base frame, roll {r:.3}°, pitch {pi:.3}°, yaw {y:.3}°; residuals {} mm; written to {}",
        mm3(f.origin_m),
        residuals.join(", "),
        path.display()
    );
    let v = json!({"command": "teach-frame", "origin_m": f.origin_m, "rpy_rad": f.rpy_rad(),
        "normal": [f.normal()[0], f.normal()[1], f.normal()[2]], "residuals_m": f.residuals_m,
        "points_base_m": touched, "file": path.display().to_string()});
    print(c, &text, v);
}
