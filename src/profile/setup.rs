//! `[setup]`: setting the cell up from the console before a polish: the touch-off's
//! probe (down the tool axis until the force passes a threshold) and the jog's moves.

use serde::{Deserialize, Serialize};

/// The fastest a touch-off may approach a part: above it, the tool's own stopping
/// distance and the servo's lag carry it too far past the threshold.
pub const MAX_PROBE_SPEED_M_PER_S: f64 = 0.005;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetupParams {
    /// The force along the tool axis that ends a touch-off's descent.
    #[serde(default = "SetupParams::default_probe_force")]
    pub probe_force_n: f64,
    /// The touch-off's speed down the tool axis (at most 5 mm/s).
    #[serde(default = "SetupParams::default_probe_speed")]
    pub probe_speed_m_per_s: f64,
    /// Its acceleration and braking.
    #[serde(default = "SetupParams::default_probe_accel")]
    pub probe_accel_m_per_s2: f64,
    /// How far down it looks before it stops with "no contact".
    #[serde(default = "SetupParams::default_probe_range")]
    pub probe_range_m: f64,
    /// How far above the contact it backs off.
    #[serde(default = "SetupParams::default_backoff")]
    pub backoff_m: f64,
    /// A jog step's limits (a jerk-limited move through the transit code).
    #[serde(default = "SetupParams::default_jog_speed")]
    pub jog_speed_m_per_s: f64,
    #[serde(default = "SetupParams::default_jog_accel")]
    pub jog_accel_m_per_s2: f64,
    #[serde(default = "SetupParams::default_jog_jerk")]
    pub jog_jerk_m_per_s3: f64,
}

impl SetupParams {
    fn default_probe_force() -> f64 {
        3.0
    }
    fn default_probe_speed() -> f64 {
        0.002
    }
    fn default_probe_accel() -> f64 {
        0.05
    }
    fn default_probe_range() -> f64 {
        0.03
    }
    fn default_backoff() -> f64 {
        0.005
    }
    fn default_jog_speed() -> f64 {
        0.02
    }
    fn default_jog_accel() -> f64 {
        0.1
    }
    fn default_jog_jerk() -> f64 {
        1.0
    }

    /// Every key with its value, for the checks (each must be positive and finite).
    pub fn keys(&self) -> [(&'static str, f64); 8] {
        [
            ("setup.probe_force_n", self.probe_force_n),
            ("setup.probe_speed_m_per_s", self.probe_speed_m_per_s),
            ("setup.probe_accel_m_per_s2", self.probe_accel_m_per_s2),
            ("setup.probe_range_m", self.probe_range_m),
            ("setup.backoff_m", self.backoff_m),
            ("setup.jog_speed_m_per_s", self.jog_speed_m_per_s),
            ("setup.jog_accel_m_per_s2", self.jog_accel_m_per_s2),
            ("setup.jog_jerk_m_per_s3", self.jog_jerk_m_per_s3),
        ]
    }

    /// A jog's limits for the transit planner.
    pub fn jog_limits(&self) -> crate::transit::Limits {
        crate::transit::Limits {
            speed_m_per_s: self.jog_speed_m_per_s,
            accel_m_per_s2: self.jog_accel_m_per_s2,
            jerk_m_per_s3: self.jog_jerk_m_per_s3,
        }
    }
}

impl Default for SetupParams {
    fn default() -> Self {
        SetupParams {
            probe_force_n: Self::default_probe_force(),
            probe_speed_m_per_s: Self::default_probe_speed(),
            probe_accel_m_per_s2: Self::default_probe_accel(),
            probe_range_m: Self::default_probe_range(),
            backoff_m: Self::default_backoff(),
            jog_speed_m_per_s: Self::default_jog_speed(),
            jog_accel_m_per_s2: Self::default_jog_accel(),
            jog_jerk_m_per_s3: Self::default_jog_jerk(),
        }
    }
}

impl SetupParams {
    /// The touch-off of `[setup]` at `period_s`, over `range_m`.
    pub fn probe(&self, period_s: f64, range_m: f64) -> saac_core::probe::ProbeSettings {
        saac_core::probe::ProbeSettings {
            speed_m_per_s: self.probe_speed_m_per_s,
            accel_m_per_s2: self.probe_accel_m_per_s2,
            force_n: self.probe_force_n,
            range_m,
            backoff_m: self.backoff_m,
            period_s,
        }
    }
}
