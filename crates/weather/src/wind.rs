//! The one wind every weather element shares: waves grow with it, particles drift with it.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::preset::Params;

/// A horizontal wind, the same everywhere (10 m above the ground or sea, as wind is quoted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct Wind {
    /// wind speed 10 m above the ground (m/s)
    #[param(range = 0.0..=40.0, default = 5.0)]
    pub speed: f64,
    /// direction the wind blows toward, degrees counter-clockwise from +X
    #[param(range = 0.0..=360.0, default = 0.0, unit = "deg")]
    pub direction_deg: f64,
}

impl Wind {
    /// Speed in m/s, clamped into its range.
    pub fn speed_mps(&self) -> f32 {
        self.clamped().speed as f32
    }

    /// Unit horizontal vector the wind blows toward.
    pub fn direction(&self) -> Vec2 {
        let radians = (self.clamped().direction_deg as f32).to_radians();
        Vec2::new(libm::cosf(radians), libm::sinf(radians))
    }

    /// The wind's velocity, m/s (horizontal: z = 0).
    pub fn velocity(&self) -> Vec3 {
        (self.direction() * self.speed_mps()).extend(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use strata_core::Validate;

    #[test]
    fn velocity_points_toward_the_direction() {
        let wind = Wind { speed: 10.0, direction_deg: 90.0 };
        let v = wind.velocity();
        assert!((v - Vec3::new(0.0, 10.0, 0.0)).length() < 1e-5, "{v}");
        let v = Wind { speed: 4.0, direction_deg: 225.0 }.velocity();
        assert!(v.x < 0.0 && v.y < 0.0 && (v.length() - 4.0).abs() < 1e-5);
    }

    #[test]
    fn out_of_range_is_reported_and_clamped() {
        let wind = Wind { speed: 99.0, direction_deg: 10.0 };
        assert!(wind.validate().is_err());
        assert_eq!(wind.speed_mps(), 40.0);
        assert!(Wind::default().validate().is_ok());
    }
}
