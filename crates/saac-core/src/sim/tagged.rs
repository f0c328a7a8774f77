//! Reading the `kind = "..."` tables (`sim.environment`, `sim.stiffness`, `sim.servo`)
//! through one flat struct each. Serde's internally tagged enums buffer the table first,
//! which loses the key path and the line of a bad value inside it, and silently ignores
//! extra keys next to a kind that takes none (`kind = "ideal"`).

use serde::Deserialize;

use super::params::{Environment, Servo, StiffnessSchedule};

/// The first key given that `kind` does not use, as an error.
fn reject_unused(kind: &str, given: &[(&str, bool)]) -> Result<(), String> {
    match given.iter().find(|(_, present)| *present) {
        Some((key, _)) => Err(format!("key `{key}` does not apply to kind = \"{kind}\"")),
        None => Ok(()),
    }
}

fn required<T>(kind: &str, key: &str, v: Option<T>) -> Result<T, String> {
    v.ok_or_else(|| format!("missing key `{key}`, required by kind = \"{kind}\""))
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum EnvironmentKind {
    Ideal,
    SpringPlate,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentTable {
    kind: EnvironmentKind,
    plate_mass_kg: Option<f64>,
    plate_damping_n_s_per_m: Option<f64>,
    friction_n: Option<f64>,
    contact_stiffness_n_per_m: Option<f64>,
    contact_damping_n_s_per_m: Option<f64>,
}

impl TryFrom<EnvironmentTable> for Environment {
    type Error = String;

    fn try_from(t: EnvironmentTable) -> Result<Self, String> {
        match t.kind {
            EnvironmentKind::Ideal => {
                reject_unused(
                    "ideal",
                    &[
                        ("plate_mass_kg", t.plate_mass_kg.is_some()),
                        ("plate_damping_n_s_per_m", t.plate_damping_n_s_per_m.is_some()),
                        ("friction_n", t.friction_n.is_some()),
                        ("contact_stiffness_n_per_m", t.contact_stiffness_n_per_m.is_some()),
                        ("contact_damping_n_s_per_m", t.contact_damping_n_s_per_m.is_some()),
                    ],
                )?;
                Ok(Environment::Ideal)
            }
            EnvironmentKind::SpringPlate => {
                let k = "spring_plate";
                Ok(Environment::SpringPlate {
                    plate_mass_kg: required(k, "plate_mass_kg", t.plate_mass_kg)?,
                    plate_damping_n_s_per_m: required(
                        k,
                        "plate_damping_n_s_per_m",
                        t.plate_damping_n_s_per_m,
                    )?,
                    friction_n: t.friction_n.unwrap_or(0.0),
                    contact_stiffness_n_per_m: required(
                        k,
                        "contact_stiffness_n_per_m",
                        t.contact_stiffness_n_per_m,
                    )?,
                    contact_damping_n_s_per_m: t.contact_damping_n_s_per_m.unwrap_or(0.0),
                })
            }
        }
    }
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum StiffnessKind {
    Constant,
    Sinusoid,
    Steps,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StiffnessTable {
    kind: StiffnessKind,
    k_n_per_m: Option<f64>,
    k0_n_per_m: Option<f64>,
    amplitude_n_per_m: Option<f64>,
    omega_rad_per_s: Option<f64>,
    steps: Option<Vec<[f64; 2]>>,
}

impl TryFrom<StiffnessTable> for StiffnessSchedule {
    type Error = String;

    fn try_from(t: StiffnessTable) -> Result<Self, String> {
        match t.kind {
            StiffnessKind::Constant => {
                let k = "constant";
                reject_unused(
                    k,
                    &[
                        ("k0_n_per_m", t.k0_n_per_m.is_some()),
                        ("amplitude_n_per_m", t.amplitude_n_per_m.is_some()),
                        ("omega_rad_per_s", t.omega_rad_per_s.is_some()),
                        ("steps", t.steps.is_some()),
                    ],
                )?;
                Ok(StiffnessSchedule::Constant {
                    k_n_per_m: required(k, "k_n_per_m", t.k_n_per_m)?,
                })
            }
            StiffnessKind::Sinusoid => {
                let k = "sinusoid";
                reject_unused(
                    k,
                    &[("k_n_per_m", t.k_n_per_m.is_some()), ("steps", t.steps.is_some())],
                )?;
                Ok(StiffnessSchedule::Sinusoid {
                    k0_n_per_m: required(k, "k0_n_per_m", t.k0_n_per_m)?,
                    amplitude_n_per_m: required(k, "amplitude_n_per_m", t.amplitude_n_per_m)?,
                    omega_rad_per_s: required(k, "omega_rad_per_s", t.omega_rad_per_s)?,
                })
            }
            StiffnessKind::Steps => {
                let k = "steps";
                reject_unused(
                    k,
                    &[
                        ("k_n_per_m", t.k_n_per_m.is_some()),
                        ("amplitude_n_per_m", t.amplitude_n_per_m.is_some()),
                        ("omega_rad_per_s", t.omega_rad_per_s.is_some()),
                    ],
                )?;
                Ok(StiffnessSchedule::Steps {
                    k0_n_per_m: required(k, "k0_n_per_m", t.k0_n_per_m)?,
                    steps: required(k, "steps", t.steps)?,
                })
            }
        }
    }
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum ServoKind {
    Ideal,
    SecondOrder,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoTable {
    kind: ServoKind,
    bandwidth_hz: Option<f64>,
    damping_ratio: Option<f64>,
    delay_periods: Option<u32>,
}

impl TryFrom<ServoTable> for Servo {
    type Error = String;

    fn try_from(t: ServoTable) -> Result<Self, String> {
        let delay_periods = t.delay_periods.unwrap_or(0);
        match t.kind {
            ServoKind::Ideal => {
                reject_unused(
                    "ideal",
                    &[
                        ("bandwidth_hz", t.bandwidth_hz.is_some()),
                        ("damping_ratio", t.damping_ratio.is_some()),
                    ],
                )?;
                Ok(Servo::Ideal { delay_periods })
            }
            ServoKind::SecondOrder => {
                let k = "second_order";
                Ok(Servo::SecondOrder {
                    bandwidth_hz: required(k, "bandwidth_hz", t.bandwidth_hz)?,
                    damping_ratio: required(k, "damping_ratio", t.damping_ratio)?,
                    delay_periods,
                })
            }
        }
    }
}
