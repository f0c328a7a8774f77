//! Task files (`profiles/tasks/*.toml`): approach, force schedule, path, finish. Read and
//! validated like profiles: unknown keys are errors, each error one line with its key.

use super::path::{strokes, PathKind};
pub use crate::validate::Invalid;
use crate::validate::{self, finite_pair, positive_finite, Num};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub approach: Approach,
    pub force: ForceSchedule,
    pub path: Path,
    #[serde(default)]
    pub finish: Finish,
}

/// Where the tool starts and how fast it may come down.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Approach {
    /// Tool height at the start of the task.
    pub start_height_m: f64,
    /// Limit on the tool-axis speed during the approach.
    pub speed_max_m_per_s: f64,
    /// Time the force must have been TRACKING before the path moves: the contact
    /// transient dies down before the feed adds its own.
    #[serde(default)]
    pub settle_s: f64,
    /// The lowest the tool may press the part to (the work frame's height): where the
    /// pre-flight checks every path point. Default: the workspace box's floor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_height_m: Option<f64>,
}

/// What `f_d` is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Along {
    /// Seconds since the path started moving (pauses do not count).
    Time,
    /// Metres of path done.
    Distance,
}

/// How `f_d` goes from one point to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Hold each point's force until the next point.
    Step,
    /// Linear from each point to the next.
    Ramp,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSchedule {
    pub along: Along,
    pub shape: Shape,
    /// `[[where, f_d_n], …]`, `where` increasing from 0; the last force holds to the end.
    pub points: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathShape {
    Raster,
    Line,
    Waypoints,
}

/// `[path]`: one flat table; which keys it needs depends on `kind` (checked in `validate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Path {
    pub kind: PathShape,
    /// Lateral speed along the path.
    pub feed_m_per_s: f64,
    /// Lateral acceleration limit (the tool stops and starts at each corner).
    pub accel_max_m_per_s2: f64,
    /// Raster: the corner it starts at, its size (x, y) and the spacing of its lines.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_m: Option<f64>,
    /// Line: its ends.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_m: Option<[f64; 2]>,
    /// Waypoints: the points.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points_m: Option<Vec<[f64; 2]>>,
}

impl Path {
    /// The shape with its keys; an error names a key that is missing or does not apply.
    pub fn geometry(&self) -> Result<PathKind, Invalid> {
        let need = |v: Option<[f64; 2]>, key: &str| {
            v.ok_or_else(|| {
                Invalid::new(
                    format!("path.{key}"),
                    "(missing)",
                    format!("required by kind = {:?}", self.kind_name()),
                )
            })
        };
        let unused: [(&str, bool); 6] = [
            ("origin_m", self.origin_m.is_some()),
            ("size_m", self.size_m.is_some()),
            ("pitch_m", self.pitch_m.is_some()),
            ("from_m", self.from_m.is_some()),
            ("to_m", self.to_m.is_some()),
            ("points_m", self.points_m.is_some()),
        ];
        let uses: &[&str] = match self.kind {
            PathShape::Raster => &["origin_m", "size_m", "pitch_m"],
            PathShape::Line => &["from_m", "to_m"],
            PathShape::Waypoints => &["points_m"],
        };
        if let Some((key, _)) = unused.iter().find(|(k, set)| *set && !uses.contains(k)) {
            return Err(Invalid::new(
                format!("path.{key}"),
                "(set)",
                format!("does not apply to kind = {:?}", self.kind_name()),
            ));
        }
        Ok(match self.kind {
            PathShape::Raster => PathKind::Raster {
                origin_m: need(self.origin_m, "origin_m")?,
                size_m: need(self.size_m, "size_m")?,
                pitch_m: self.pitch_m.ok_or_else(|| {
                    Invalid::new("path.pitch_m", "(missing)", "required by kind = \"raster\"")
                })?,
            },
            PathShape::Line => PathKind::Line {
                from_m: need(self.from_m, "from_m")?,
                to_m: need(self.to_m, "to_m")?,
            },
            PathShape::Waypoints => PathKind::Waypoints {
                points_m: self.points_m.clone().ok_or_else(|| {
                    Invalid::new("path.points_m", "(missing)", "required by kind = \"waypoints\"")
                })?,
            },
        })
    }

    fn kind_name(&self) -> &'static str {
        match self.kind {
            PathShape::Raster => "raster",
            PathShape::Line => "line",
            PathShape::Waypoints => "waypoints",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Finish {
    /// Time to stay pressed at the end of the path before lifting off.
    #[serde(default)]
    pub dwell_s: f64,
    /// How many times the whole path is run.
    #[serde(default = "Finish::default_repeat")]
    pub repeat: u32,
    /// The height the tool lifts off to and returns home at. Default: the profile's
    /// `start.safe_x_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safe_height_m: Option<f64>,
}

impl Finish {
    fn default_repeat() -> u32 {
        1
    }
}

impl Default for Finish {
    fn default() -> Self {
        Finish {
            dwell_s: 0.0,
            repeat: 1,
            safe_height_m: None,
        }
    }
}

impl Task {
    /// The task's own heights in the work frame: the contact below the start, the safe
    /// height above both.
    fn validate_heights(&self) -> Result<(), Invalid> {
        let start = self.approach.start_height_m;
        if let Some(c) = self.approach.contact_height_m {
            if !c.is_finite() || c >= start {
                return Err(Invalid::new(
                    "approach.contact_height_m",
                    Num(c),
                    format!(
                        "must be finite and below approach.start_height_m = {}",
                        Num(start)
                    ),
                ));
            }
        }
        if let Some(h) = self.finish.safe_height_m {
            let contact = self.approach.contact_height_m.unwrap_or(f64::NEG_INFINITY);
            if !h.is_finite() || h <= contact {
                return Err(Invalid::new(
                    "finish.safe_height_m",
                    Num(h),
                    format!(
                        "must be finite and above approach.contact_height_m = {}",
                        Num(contact)
                    ),
                ));
            }
            if h < start {
                return Err(Invalid::new(
                    "finish.safe_height_m",
                    Num(h),
                    format!("must be at or above approach.start_height_m = {}", Num(start)),
                ));
            }
        }
        Ok(())
    }
}

/// Lateral coordinates stay within this of the part frame's origin (the AUBO-i5 reaches
/// 886 mm), m.
pub const REACH_M: f64 = 1.0;
/// The fastest lateral feed a task may ask for, m/s.
pub const FEED_MAX_M_PER_S: f64 = 0.1;
/// The longest distance a pause, a hold or a fault may take to stop the path (feed²/2a), m.
pub const BRAKE_MAX_M: f64 = 0.002;
/// The longest dwell, s, and the longest run through the path, m.
pub const DWELL_MAX_S: f64 = 600.0;
pub const PATH_MAX_M: f64 = 100.0;

fn in_reach(key: &str, p: [f64; 2]) -> Result<(), Invalid> {
    finite_pair(key, p)?;
    if p.iter().all(|v| v.abs() <= REACH_M) {
        Ok(())
    } else {
        Err(Invalid::new(
            key,
            format!("[{}, {}]", Num(p[0]), Num(p[1])),
            format!("must be within ±{REACH_M} m of the part's origin"),
        ))
    }
}

impl Task {
    pub fn validate(&self) -> Result<(), Invalid> {
        validate::name(&self.name)?;
        self.validate_heights()?;
        self.validate_approach()?;
        self.validate_force()?;
        self.validate_feed()?;
        let kind = self.path.geometry()?;
        validate_geometry(&kind)?;
        validate_length(&kind)?;
        self.validate_finish()
    }

    fn validate_approach(&self) -> Result<(), Invalid> {
        if !self.approach.start_height_m.is_finite() {
            return Err(Invalid::new(
                "approach.start_height_m",
                self.approach.start_height_m,
                "must be finite",
            ));
        }
        positive_finite("approach.speed_max_m_per_s", self.approach.speed_max_m_per_s)?;
        let settle = self.approach.settle_s;
        if !(settle.is_finite() && (0.0..=60.0).contains(&settle)) {
            return Err(Invalid::new("approach.settle_s", settle, "must be in [0, 60] s"));
        }
        Ok(())
    }

    /// The force profile's points: from 0, increasing, each with a positive force.
    fn validate_force(&self) -> Result<(), Invalid> {
        let f = &self.force;
        if f.points.is_empty() {
            return Err(Invalid::new(
                "force.points",
                "[]",
                "needs at least one [where, f_d_n] point",
            ));
        }
        let mut last = f64::NEG_INFINITY;
        for (i, [w, fd]) in f.points.iter().copied().enumerate() {
            let key = format!("force.points[{i}]");
            if !(w.is_finite() && w >= 0.0) || (i == 0 && w != 0.0) {
                return Err(Invalid::new(
                    key,
                    w,
                    "positions start at 0 and are finite and >= 0",
                ));
            }
            if w <= last {
                return Err(Invalid::new(key, w, "positions must increase"));
            }
            positive_finite(&key, fd)?;
            last = w;
        }
        Ok(())
    }

    /// The feed, and an acceleration that stops it within [`BRAKE_MAX_M`].
    fn validate_feed(&self) -> Result<(), Invalid> {
        let (feed, accel) = (self.path.feed_m_per_s, self.path.accel_max_m_per_s2);
        positive_finite("path.feed_m_per_s", feed)?;
        if feed > FEED_MAX_M_PER_S {
            return Err(Invalid::new(
                "path.feed_m_per_s",
                Num(feed),
                format!("must be at most {FEED_MAX_M_PER_S} m/s"),
            ));
        }
        positive_finite("path.accel_max_m_per_s2", accel)?;
        // A pause, a hold or a fault brakes the path at this limit: it must stop it soon.
        let brake_m = feed * feed / (2.0 * accel);
        if brake_m > BRAKE_MAX_M {
            return Err(Invalid::new(
                "path.accel_max_m_per_s2",
                Num(accel),
                format!(
                    "stops the feed in {:.1} mm, more than {} mm: raise it to {} m/s² or more",
                    brake_m * 1e3,
                    BRAKE_MAX_M * 1e3,
                    feed * feed / (2.0 * BRAKE_MAX_M)
                ),
            ));
        }
        Ok(())
    }

    fn validate_finish(&self) -> Result<(), Invalid> {
        let dwell = self.finish.dwell_s;
        if !(dwell.is_finite() && (0.0..=DWELL_MAX_S).contains(&dwell)) {
            return Err(Invalid::new(
                "finish.dwell_s",
                Num(dwell),
                format!("must be in [0, {DWELL_MAX_S}] s"),
            ));
        }
        if !(1..=1000).contains(&self.finish.repeat) {
            return Err(Invalid::new(
                "finish.repeat",
                self.finish.repeat,
                "must be 1 to 1000",
            ));
        }
        Ok(())
    }
}

/// Each kind of path within reach, and with lines or points in a sane number.
fn validate_geometry(kind: &PathKind) -> Result<(), Invalid> {
    match kind {
        PathKind::Raster {
            origin_m,
            size_m,
            pitch_m,
        } => {
            in_reach("path.origin_m", *origin_m)?;
            in_reach("path.size_m", *size_m)?;
            in_reach("path.size_m", [origin_m[0] + size_m[0], origin_m[1] + size_m[1]])?;
            positive_finite("path.size_m", size_m[0])?;
            if !(size_m[1].is_finite() && size_m[1] >= 0.0) {
                return Err(Invalid::new(
                    "path.size_m",
                    size_m[1],
                    "the y size must be >= 0 (0: one line)",
                ));
            }
            positive_finite("path.pitch_m", *pitch_m)?;
            if size_m[1] > 0.0 && *pitch_m > size_m[1] {
                return Err(Invalid::new(
                    "path.pitch_m",
                    pitch_m,
                    "is wider than the rectangle (size_m's y): use a line, or a smaller pitch",
                ));
            }
            if size_m[1] / pitch_m > 10_000.0 {
                return Err(Invalid::new(
                    "path.pitch_m",
                    pitch_m,
                    "gives more than 10,000 lines",
                ));
            }
        }
        PathKind::Line { from_m, to_m } => {
            in_reach("path.from_m", *from_m)?;
            in_reach("path.to_m", *to_m)?;
            if from_m == to_m {
                return Err(Invalid::new(
                    "path.to_m",
                    format!("[{}, {}]", to_m[0], to_m[1]),
                    "equals path.from_m: a line needs length",
                ));
            }
        }
        PathKind::Waypoints { points_m } => {
            if points_m.len() < 2 {
                return Err(Invalid::new(
                    "path.points_m",
                    points_m.len(),
                    "needs at least two points",
                ));
            }
            if points_m.len() > 10_000 {
                return Err(Invalid::new(
                    "path.points_m",
                    points_m.len(),
                    "more than 10,000 points",
                ));
            }
            for (i, p) in points_m.iter().enumerate() {
                in_reach(&format!("path.points_m[{i}]"), *p)?;
            }
        }
    }
    Ok(())
}

/// The whole run through the path: at least 1 mm, at most [`PATH_MAX_M`].
fn validate_length(kind: &PathKind) -> Result<(), Invalid> {
    let length_m: f64 = strokes(kind).iter().map(|s| s.length_m()).sum();
    if length_m < 1e-3 {
        return Err(Invalid::new(
            "path",
            format!("{:.3} mm", length_m * 1e3),
            "has no length (at least 1 mm)",
        ));
    }
    if length_m > PATH_MAX_M {
        return Err(Invalid::new(
            "path",
            format!("{length_m:.1} m"),
            format!("is longer than {PATH_MAX_M} m"),
        ));
    }
    Ok(())
}
