//! The figure as plain data: panels of series, shaded spans and vertical markers on one
//! shared x axis, or a map panel with an axis pair of its own. No log types: whatever
//! holds its data (a log, a simulation in memory) can fill one and hand it to `render`.

/// A colour, 8 bits a channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Style {
    pub colour: Rgb,
    /// Stroke width, px.
    pub width: u32,
    pub dash: Dash,
}

/// What a series draws.
#[derive(Debug, Clone, PartialEq)]
pub enum Data {
    /// A line through `(x, y)` in x order; a non-finite `y` breaks it. Decimated data
    /// holds each bucket's minimum then its maximum, so the line covers both.
    Line(Vec<(f64, f64)>),
    /// A band filled between `lo` and `hi`: `(x, lo, hi)` in x order, light; a
    /// non-finite bound breaks it.
    Band(Vec<(f64, f64, f64)>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's entry (empty: none).
    pub label: String,
    pub data: Data,
    pub style: Style,
}

/// A light background span `[x0, x1]` (a phase of the run).
#[derive(Debug, Clone, PartialEq)]
pub struct Shade {
    pub x0: f64,
    pub x1: f64,
    /// What it stands for (the figure's key lists each label once).
    pub label: String,
    pub colour: Rgb,
}

/// A vertical line at `x` (an event, the review's cursor), labelled on the top panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    pub x: f64,
    pub label: String,
    pub colour: Rgb,
}

/// One cell of a map: a rectangle in the map's units with a value on the colour scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub value: f64,
}

/// A panel with axes of its own (not time): cells coloured by value, 0 (white) to
/// `value_max` (dark red), with a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    pub x_label: String,
    pub value_label: String,
    pub x_range: [f64; 2],
    pub y_range: [f64; 2],
    pub cells: Vec<MapCell>,
    pub value_max: f64,
    /// A line drawn over the cells (the planned path), in the map's units.
    pub path: Vec<(f64, f64)>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    /// With its unit: "force, N".
    pub y_label: String,
    pub series: Vec<Series>,
    pub shades: Vec<Shade>,
    pub markers: Vec<Marker>,
    /// `Some`: a map panel (its series, shades and markers are not drawn).
    pub map: Option<Map>,
    /// The y axis's range when the panel sets it (the force panel); `None`: its series'
    /// extent, padded.
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    pub fn new(title: impl Into<String>, y_label: impl Into<String>) -> Panel {
        Panel {
            title: title.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            shades: Vec::new(),
            markers: Vec::new(),
            map: None,
            y_range: None,
        }
    }

    /// The finite y values of its series, lowest and highest (`None` without any).
    pub fn y_extent(&self) -> Option<(f64, f64)> {
        extent(&self.series)
    }
}

/// The finite y values of `series`, lowest and highest (`None` without any).
pub fn extent<'a>(series: impl IntoIterator<Item = &'a Series>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut see = |v: f64| {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    };
    for s in series {
        match &s.data {
            Data::Line(p) => p.iter().for_each(|&(_, y)| see(y)),
            Data::Band(p) => p.iter().for_each(|&(_, a, b)| {
                see(a);
                see(b)
            }),
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Panels stacked top to bottom; the time panels share `x_range`.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    /// A second line under the title (the runs' dates, a note), may be empty.
    pub subtitle: String,
    /// The shared axis's label, with its unit: "time, s".
    pub x_label: String,
    pub x_range: [f64; 2],
    /// Shown before the shades' key ("phases of a.mcap:"), may be empty.
    pub shade_title: String,
    pub panels: Vec<Panel>,
    pub width_px: u32,
    pub height_px: u32,
}

/// The sizes `render` accepts, px.
pub const MIN_SIZE_PX: (u32, u32) = (320, 240);
pub const MAX_SIZE_PX: (u32, u32) = (8000, 8000);

impl Figure {
    /// The shades' labels and colours, each once, in order of appearance.
    pub fn shade_key(&self) -> Vec<(String, Rgb)> {
        let mut key: Vec<(String, Rgb)> = Vec::new();
        for s in self.panels.iter().flat_map(|p| &p.shades) {
            if !key.iter().any(|(l, _)| *l == s.label) {
                key.push((s.label.clone(), s.colour));
            }
        }
        key
    }
}
