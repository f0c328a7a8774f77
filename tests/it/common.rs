//! Shared test helpers: a Table-I profile (Liu & Li 2023, simulation case S1) built from
//! TOML text, with the pieces the tests vary exposed as fields.

use std::path::Path;

use saac_console::control::ControlCore;
use saac_console::cycle::{Cycle, Mode};
use saac_console::profile::{self, Profile};
use saac_console::sim::Simulator;

/// Control period of Table I.
pub const T_S: f64 = 0.005;

/// Table I: m = 5, b = 600, k = 1000, k̂0 = 1500, x̂0 = −0.25, x_e = −0.27, α = β = 1,
/// k_p = 3, k_d = 0.1, T = 0.005, start at x̂0 = −0.25; S1: f_d = 10 N, k_e = 1000 N/m.
#[derive(Debug, Clone)]
pub struct TableI {
    /// "ac", "aac" or "saac".
    pub controller: &'static str,
    pub f_d_n: f64,
    pub f_d_rate_n_per_s: Option<f64>,
    pub k_e_n_per_m: f64,
    pub ac_x_d_m: Option<f64>,
    pub safe_x_m: Option<f64>,
    pub retract_speed_m_per_s: Option<f64>,
    /// Body of the `[limits]` table (TOML lines), empty for none.
    pub limits: String,
    /// Body of `[sim.sensor]`, empty for the ideal sensor.
    pub sensor: String,
    /// Inline table for `sim.environment`.
    pub environment: String,
    pub substeps: u32,
    /// Clamp on k̂_e (Table I has none; wide by default so that it never acts).
    pub k_hat_range_n_per_m: [f64; 2],
    /// Body of the `[safety]` table (TOML lines), empty for the defaults.
    pub safety: String,
}

impl Default for TableI {
    fn default() -> Self {
        TableI {
            controller: "saac",
            f_d_n: 10.0,
            f_d_rate_n_per_s: None,
            k_e_n_per_m: 1000.0,
            ac_x_d_m: None,
            safe_x_m: None,
            retract_speed_m_per_s: None,
            limits: String::new(),
            sensor: String::new(),
            environment: r#"{ kind = "ideal" }"#.into(),
            substeps: 20,
            k_hat_range_n_per_m: [1.0, 1.0e6],
            safety: String::new(),
        }
    }
}

fn opt(key: &str, v: Option<f64>) -> String {
    v.map(|v| format!("{key} = {v:?}\n")).unwrap_or_default()
}

impl TableI {
    pub fn toml(&self) -> String {
        format!(
            r#"name = "table-i"

[control]
period_s = 0.005
controller = "{controller}"
gains = {{ m_kg = 5.0, b_n_s_per_m = 600.0, k_n_per_m = 1000.0, k_p = 3.0, k_d_s = 0.1, alpha = 1.0, beta = 1.0 }}
k_hat0_n_per_m = 1500.0
x_hat0_m = -0.25
k_hat_range_n_per_m = {k_range:?}
x_hat_range_m = [-1.0, 1.0]
{ac}
[set_point]
f_d_n = {f_d:?}
{rate}
[start]
x_m = -0.25
{safe}{speed}
[limits]
{limits}

[safety]
{safety}

[sim]
x_e_m = -0.27
substeps = {substeps}
environment = {env}
stiffness = {{ kind = "constant", k_n_per_m = {k_e:?} }}

[sim.sensor]
{sensor}
"#,
            controller = self.controller,
            ac = opt("ac_x_d_m", self.ac_x_d_m),
            f_d = self.f_d_n,
            rate = opt("f_d_rate_n_per_s", self.f_d_rate_n_per_s),
            safe = opt("safe_x_m", self.safe_x_m),
            speed = opt("retract_speed_m_per_s", self.retract_speed_m_per_s),
            limits = self.limits,
            k_range = self.k_hat_range_n_per_m,
            safety = self.safety,
            substeps = self.substeps,
            env = self.environment,
            k_e = self.k_e_n_per_m,
            sensor = self.sensor,
        )
    }

    pub fn build(&self) -> Profile {
        let text = self.toml();
        match profile::parse(&text, Path::new("inline.toml")) {
            Ok(p) => p,
            Err(e) => panic!("test profile does not parse: {e}\n{text}"),
        }
    }
}

/// The S1 profile under `controller`.
pub fn s1(controller: &'static str) -> Profile {
    TableI {
        controller,
        ..TableI::default()
    }
    .build()
}

/// A core and a simulator for one closed-loop run.
pub struct Loop {
    pub core: ControlCore,
    pub sim: Simulator,
    pub n: u64,
}

impl Loop {
    pub fn new(p: &Profile) -> Self {
        Loop {
            core: ControlCore::new(&p.core_params(), Mode::Run),
            sim: Simulator::new(&p.sim, p.control.period_s, p.start.x_m),
            n: 0,
        }
    }

    /// One period: measure, step the core, send the command to the simulator.
    pub fn period(&mut self) -> Cycle {
        let fb = self.sim.measure();
        let t_s = self.n as f64 * self.core.period_s();
        let c = self.core.step(t_s, fb);
        self.sim.advance(c.x_c_m);
        self.n += 1;
        c
    }

    /// Run `periods` periods, returning the last cycle.
    pub fn run(&mut self, periods: u64) -> Cycle {
        let mut last = Cycle::default();
        for _ in 0..periods {
            last = self.period();
        }
        last
    }
}
