//! One face of the finite-volume scheme: Audusse et al.'s hydrostatic reconstruction (2004)
//! with the HLL Riemann solver. The reconstruction lowers each side's depth to the higher bed
//! of the two, which keeps a lake at rest exactly at rest and depths non-negative under the
//! CFL condition; the bed-slope source lives entirely in the two sides' pressure terms.

/// Gravity, m/s^2.
pub const G: f64 = 9.81;

/// Below this depth a cell holds no momentum (its velocity is undefined), m.
pub const VELOCITY_DEPTH: f64 = 1e-6;

/// A cell's state seen across one face: depth, velocity along the face's normal and along the
/// face, and the bed's height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Side {
    pub h: f64,
    pub normal: f64,
    pub tangent: f64,
    pub bed: f64,
}

/// What crosses one face per unit length and time: the mass flux, the normal momentum flux as
/// each neighbour sees it (each with its own reconstructed pressure taken out, which is the
/// bed-slope source), and the tangential momentum flux.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaceFlux {
    pub mass: f64,
    pub normal_left: f64,
    pub normal_right: f64,
    pub tangent: f64,
}

/// Velocity from depth and discharge; zero in a dry cell.
#[inline]
pub fn velocity(h: f64, q: f64) -> f64 {
    if h > VELOCITY_DEPTH { q / h } else { 0.0 }
}

#[inline]
fn physical(h: f64, un: f64, ut: f64) -> [f64; 3] {
    let q = h * un;
    [q, q * un + 0.5 * G * h * h, q * ut]
}

/// The flux through the face between `left` and `right` (the normal points from left to right).
pub fn face_flux(left: Side, right: Side) -> FaceFlux {
    let bed = left.bed.max(right.bed);
    let hl = (left.h + left.bed - bed).max(0.0);
    let hr = (right.h + right.bed - bed).max(0.0);
    let pressure_left = 0.5 * G * hl * hl;
    let pressure_right = 0.5 * G * hr * hr;
    if hl <= 0.0 && hr <= 0.0 {
        return FaceFlux::default();
    }
    let (cl, cr) = (libm::sqrt(G * hl), libm::sqrt(G * hr));
    let sl = (left.normal - cl).min(right.normal - cr);
    let sr = (left.normal + cl).max(right.normal + cr);
    let fl = physical(hl, left.normal, left.tangent);
    let fr = physical(hr, right.normal, right.tangent);
    let flux = if sl >= 0.0 {
        fl
    } else if sr <= 0.0 {
        fr
    } else {
        // HLL written as FL plus a correction, so that equal states give FL to the bit (a
        // lake at rest stays at rest exactly, not to rounding).
        let ul = [hl, hl * left.normal, hl * left.tangent];
        let ur = [hr, hr * right.normal, hr * right.tangent];
        let k = sl / (sr - sl);
        std::array::from_fn(|n| fl[n] + k * (fl[n] - fr[n] + sr * (ur[n] - ul[n])))
    };
    FaceFlux {
        mass: flux[0],
        normal_left: flux[1] - pressure_left,
        normal_right: flux[1] - pressure_right,
        tangent: flux[2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn still_water_over_a_step_exchanges_nothing() {
        // Level 1 m over beds at 0 and 0.4 m.
        let left = Side { h: 1.0, normal: 0.0, tangent: 0.0, bed: 0.0 };
        let right = Side { h: 0.6, normal: 0.0, tangent: 0.0, bed: 0.4 };
        let f = face_flux(left, right);
        assert_eq!(f.mass, 0.0);
        assert_eq!(f.tangent, 0.0);
        assert_eq!((f.normal_left, f.normal_right), (0.0, 0.0));
    }

    #[test]
    fn a_dam_break_pushes_water_towards_the_shallow_side() {
        let left = Side { h: 2.0, normal: 0.0, tangent: 0.0, bed: 0.0 };
        let right = Side { h: 0.5, normal: 0.0, tangent: 0.0, bed: 0.0 };
        assert!(face_flux(left, right).mass > 0.0);
        assert!(face_flux(right, left).mass < 0.0);
        // Water below a higher dry bank cannot climb it.
        let bank = Side { h: 0.0, normal: 0.0, tangent: 0.0, bed: 3.0 };
        assert_eq!(face_flux(left, bank).mass, 0.0);
    }
}
