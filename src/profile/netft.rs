//! `[netft]`: an Ethernet force/torque sensor streaming RDT over UDP (ATI Net F/T and
//! Axia, OnRobot HEX), and `[[netft.fault]]`, the faults `saac emulate` plays on it.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetftParams {
    /// The sensor's `host:port` (RDT listens on UDP 49152).
    #[serde(default = "NetftParams::default_address")]
    pub address: String,
    /// `saac emulate` (or, with the simulated arm, the run itself) plays the sensor.
    #[serde(default)]
    pub emulated: bool,
    /// The sensor's calibration: counts per newton and per newton-metre (ATI: `cfgcpf`
    /// and `cfgcpt` in netftapi2.xml; OnRobot HEX: 10,000 and 100,000).
    #[serde(default = "NetftParams::default_counts_per_n")]
    pub counts_per_n: f64,
    #[serde(default = "NetftParams::default_counts_per_nm")]
    pub counts_per_nm: f64,
    /// The sensor's frame in the flange frame: roll, pitch, yaw (rad, applied as
    /// Rz·Ry·Rx) and its origin (m). Identity for a sensor mounted square on the flange.
    #[serde(default)]
    pub sensor_rpy_rad: [f64; 3],
    #[serde(default)]
    pub sensor_xyz_m: [f64; 3],
    /// No record for this long: the feedback is stale (fault, hold).
    #[serde(default = "NetftParams::default_stale")]
    pub stale_s: f64,
    /// The first record must arrive within this after the start request.
    #[serde(default = "NetftParams::default_connect_timeout")]
    pub connect_timeout_s: f64,
    /// Zero the sensor at the start, in free space: `"sensor"` sends RDT's software bias
    /// (0x0042) and waits for the biased stream; `"console"` averages `tare_periods`
    /// periods' readings into the console's own offset; `"none"` keeps the raw zero.
    #[serde(default)]
    pub tare: NetftTare,
    /// Periods averaged by a `"console"` tare.
    #[serde(default = "NetftParams::default_tare_periods")]
    pub tare_periods: u32,
    /// The emulator's rate, Hz (1,000–7,000). A real sensor's rate is set on the sensor.
    #[serde(default = "NetftParams::default_rate")]
    pub rate_hz: f64,
    /// Faults of the emulated sensor, in wall-clock seconds since streaming started.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fault: Vec<NetftFault>,
}

impl NetftParams {
    /// Periods of the console's own tare at the start (0 unless `tare = "console"`).
    pub fn console_tare_periods(&self) -> u32 {
        if self.tare == NetftTare::Console {
            self.tare_periods
        } else {
            0
        }
    }

    fn default_address() -> String {
        "127.0.0.1:49152".into()
    }
    fn default_counts_per_n() -> f64 {
        1e6
    }
    fn default_counts_per_nm() -> f64 {
        1e6
    }
    fn default_stale() -> f64 {
        0.02
    }
    fn default_connect_timeout() -> f64 {
        2.0
    }
    fn default_tare_periods() -> u32 {
        100
    }
    fn default_rate() -> f64 {
        1000.0
    }
}

impl Default for NetftParams {
    fn default() -> Self {
        NetftParams {
            address: Self::default_address(),
            emulated: false,
            counts_per_n: Self::default_counts_per_n(),
            counts_per_nm: Self::default_counts_per_nm(),
            sensor_rpy_rad: [0.0; 3],
            sensor_xyz_m: [0.0; 3],
            stale_s: Self::default_stale(),
            connect_timeout_s: Self::default_connect_timeout(),
            tare: NetftTare::default(),
            tare_periods: Self::default_tare_periods(),
            rate_hz: Self::default_rate(),
            fault: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetftTare {
    #[default]
    None,
    Sensor,
    Console,
}

/// A fault of the emulated sensor, active while `at <= t < at + duration` (wall-clock s
/// since the stream started); `rate` is the share of records it hits (drop, duplicate,
/// reorder), 1 by default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetftFault {
    pub kind: NetftFaultKind,
    pub at: f64,
    #[serde(default)]
    pub duration: f64,
    #[serde(default = "NetftFault::default_rate")]
    pub rate: f64,
}

impl NetftFault {
    fn default_rate() -> f64 {
        1.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NetftFaultKind {
    /// Records not sent (their sequence numbers are skipped).
    Drop,
    /// Records sent twice.
    Duplicate,
    /// Each hit record is held back and sent after the next one.
    Reorder,
    /// A non-zero status word (0x8000_0000: the sensor's error bit).
    Status,
    /// Nothing sent.
    Silence,
    /// Records cut short (20 bytes).
    Short,
}

impl NetftFaultKind {
    pub fn name(self) -> &'static str {
        match self {
            NetftFaultKind::Drop => "drop",
            NetftFaultKind::Duplicate => "duplicate",
            NetftFaultKind::Reorder => "reorder",
            NetftFaultKind::Status => "status",
            NetftFaultKind::Silence => "silence",
            NetftFaultKind::Short => "short",
        }
    }
}

/// At most this many faults a profile.
pub const MAX_NETFT_FAULTS: usize = 16;
/// The emulator's rates, Hz (ATI Net F/T streams up to 7 kHz).
pub const RATE_RANGE_HZ: [f64; 2] = [1000.0, 7000.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_table_gives_the_defaults() {
        let a: NetftParams = toml::from_str("").unwrap();
        assert_eq!(a, NetftParams::default());
        let t: NetftParams = toml::from_str(
            "tare = \"sensor\"\n[[fault]]\nkind = \"drop\"\nat = 1.0\nduration = 2.0\nrate = 0.01\n",
        )
        .unwrap();
        assert_eq!(t.tare, NetftTare::Sensor);
        assert_eq!(t.fault[0].kind, NetftFaultKind::Drop);
    }
}
