//! The part's surface under the tool, as a function of the lateral position: its height
//! (added to `x_e`) and its stiffness (scaling `k_e`). A pass across it is the paper's
//! "dynamic environment" for real.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Surface {
    /// Height and stiffness the same everywhere.
    #[default]
    Flat,
    /// A plane: height changes by `slope_x` m per m along x and `slope_y` along y.
    Tilted { slope_x: f64, slope_y: f64 },
    /// `amplitude_m · sin(2π x / wavelength_m)` along x.
    Wavy { amplitude_m: f64, wavelength_m: f64 },
    /// A disc of softer material (leather on steel): inside it the stiffness is
    /// `k_factor` times the schedule's, with a `blend_m` wide linear transition.
    SoftPatch {
        center_m: [f64; 2],
        radius_m: f64,
        k_factor: f64,
        blend_m: f64,
    },
    /// The surface steps by `height_m` where x passes `edge_x_m`, over `blend_m`.
    StepEdge {
        edge_x_m: f64,
        height_m: f64,
        blend_m: f64,
    },
}

/// 0 → 1 across `[a, a + w]` (a step when `w` is 0).
fn ramp(v: f64, a: f64, w: f64) -> f64 {
    if w <= 0.0 {
        f64::from(u8::from(v >= a))
    } else {
        ((v - a) / w).clamp(0.0, 1.0)
    }
}

impl Surface {
    /// Height of the surface above its rest `x_e` at lateral position `xy_m`.
    pub fn height_m(&self, xy_m: [f64; 2]) -> f64 {
        match *self {
            Surface::Flat | Surface::SoftPatch { .. } => 0.0,
            Surface::Tilted { slope_x, slope_y } => slope_x * xy_m[0] + slope_y * xy_m[1],
            Surface::Wavy {
                amplitude_m,
                wavelength_m,
            } => amplitude_m * (2.0 * std::f64::consts::PI * xy_m[0] / wavelength_m).sin(),
            Surface::StepEdge {
                edge_x_m,
                height_m,
                blend_m,
            } => height_m * ramp(xy_m[0], edge_x_m, blend_m),
        }
    }

    /// Factor on the stiffness schedule at `xy_m`.
    pub fn k_factor(&self, xy_m: [f64; 2]) -> f64 {
        match *self {
            Surface::SoftPatch {
                center_m,
                radius_m,
                k_factor,
                blend_m,
            } => {
                let r = (xy_m[0] - center_m[0]).hypot(xy_m[1] - center_m[1]);
                // 1 outside, k_factor inside, linear across the blend ring.
                let inside = 1.0 - ramp(r, radius_m, blend_m);
                1.0 + (k_factor - 1.0) * inside
            }
            _ => 1.0,
        }
    }

    /// One-line reason if the surface is non-physical.
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let fin = |k: &'static str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err((k, v, "must be finite"))
            }
        };
        match *self {
            Surface::Flat => Ok(()),
            Surface::Tilted { slope_x, slope_y } => {
                fin("sim.surface.slope_x", slope_x)?;
                fin("sim.surface.slope_y", slope_y)
            }
            Surface::Wavy {
                amplitude_m,
                wavelength_m,
            } => {
                fin("sim.surface.amplitude_m", amplitude_m)?;
                if !(wavelength_m.is_finite() && wavelength_m > 0.0) {
                    return Err(("sim.surface.wavelength_m", wavelength_m, "must be > 0"));
                }
                Ok(())
            }
            Surface::SoftPatch {
                center_m,
                radius_m,
                k_factor,
                blend_m,
            } => {
                fin("sim.surface.center_m", center_m[0])?;
                fin("sim.surface.center_m", center_m[1])?;
                if !(radius_m.is_finite() && radius_m > 0.0) {
                    return Err(("sim.surface.radius_m", radius_m, "must be > 0"));
                }
                if !(k_factor.is_finite() && k_factor > 0.0) {
                    return Err((
                        "sim.surface.k_factor",
                        k_factor,
                        "must be > 0: a surface always pushes back",
                    ));
                }
                if !(blend_m.is_finite() && blend_m >= 0.0) {
                    return Err(("sim.surface.blend_m", blend_m, "must be >= 0"));
                }
                Ok(())
            }
            Surface::StepEdge {
                edge_x_m,
                height_m,
                blend_m,
            } => {
                fin("sim.surface.edge_x_m", edge_x_m)?;
                fin("sim.surface.height_m", height_m)?;
                if !(blend_m.is_finite() && blend_m >= 0.0) {
                    return Err(("sim.surface.blend_m", blend_m, "must be >= 0"));
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heights_and_stiffness_by_hand() {
        assert_eq!(Surface::Flat.height_m([1.0, 2.0]), 0.0);
        let t = Surface::Tilted {
            slope_x: 0.01,
            slope_y: -0.02,
        };
        assert!((t.height_m([0.1, 0.05]) - (0.001 - 0.001)).abs() < 1e-15);
        let w = Surface::Wavy {
            amplitude_m: 0.001,
            wavelength_m: 0.04,
        };
        assert!((w.height_m([0.01, 0.0]) - 0.001).abs() < 1e-15); // a quarter wave
        assert!(w.height_m([0.02, 0.0]).abs() < 1e-15);
        let p = Surface::SoftPatch {
            center_m: [0.05, 0.0],
            radius_m: 0.01,
            k_factor: 0.25,
            blend_m: 0.002,
        };
        assert_eq!(p.k_factor([0.05, 0.0]), 0.25);
        assert_eq!(p.k_factor([0.0, 0.0]), 1.0);
        // Half-way across the blend ring: 1 + (0.25 − 1)·0.5 = 0.625.
        assert!((p.k_factor([0.061, 0.0]) - 0.625).abs() < 1e-12);
        let e = Surface::StepEdge {
            edge_x_m: 0.05,
            height_m: -0.0005,
            blend_m: 0.0,
        };
        assert_eq!(
            (e.height_m([0.049, 0.0]), e.height_m([0.05, 0.0])),
            (0.0, -0.0005)
        );
    }

    #[test]
    fn non_physical_surfaces_are_refused() {
        assert!(Surface::Wavy {
            amplitude_m: 0.001,
            wavelength_m: 0.0
        }
        .check()
        .is_err());
        assert!(Surface::SoftPatch {
            center_m: [0.0, 0.0],
            radius_m: 0.01,
            k_factor: 0.0,
            blend_m: 0.0
        }
        .check()
        .is_err());
        assert!(Surface::Tilted {
            slope_x: f64::NAN,
            slope_y: 0.0
        }
        .check()
        .is_err());
        assert!(Surface::Flat.check().is_ok());
    }
}
