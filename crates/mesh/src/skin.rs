//! Linear blend skinning as UsdSkel defines it, in plain geometry: forward kinematics from
//! joint-local transforms, skinning transforms, and the blend of points and normals.
//!
//! Column vectors throughout: UsdSkel's row-vector `p * geomBind * inverse(bind_j) * world_j`
//! is `world_j * bind_j.inverse() * geom_bind * p` here. Transforms are f64 so that a point
//! far from the skeleton's origin keeps its precision until the end.

use glam::{DMat3, DMat4, DVec3, Quat, Vec3};
use rayon::prelude::*;

/// A joint-local transform as UsdSkel animates it: scale, then rotate, then translate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTrs {
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl JointTrs {
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_scale_rotation_translation(
            self.scale.as_dvec3(),
            self.rotation.as_dquat().normalize(),
            self.translation.as_dvec3(),
        )
    }
}

/// Each joint's transform in skeleton space from its joint-local one (`local`) and its
/// parent (`parents[j]`, always an earlier joint, `None` for a root).
pub fn forward_kinematics(parents: &[Option<usize>], local: &[DMat4]) -> Vec<DMat4> {
    let mut world: Vec<DMat4> = Vec::with_capacity(local.len());
    for (j, (&parent, &m)) in parents.iter().zip(local).enumerate() {
        let parent = parent.map(|p| {
            assert!(p < j, "joint {j}'s parent {p} must come before it");
            world[p]
        });
        world.push(parent.map_or(m, |p| p * m));
    }
    world
}

/// Checks that every parent comes before its child; returns what is wrong.
pub fn check_parents(parents: &[Option<usize>]) -> Result<(), String> {
    match parents.iter().enumerate().find(|&(j, p)| p.is_some_and(|p| p >= j)) {
        Some((j, p)) => Err(format!("joint {j}'s parent {} does not come before it", p.unwrap_or_default())),
        None => Ok(()),
    }
}

/// What moves a bound point with joint `j`: `world_j * bind_j^-1`.
pub fn skinning_transforms(world: &[DMat4], bind: &[DMat4]) -> Vec<DMat4> {
    world.iter().zip(bind).map(|(w, b)| *w * b.inverse()).collect()
}

/// Joint influences, `per_point` (UsdSkel's elementSize) consecutive (joint, weight) pairs per
/// point, or one block of `per_point` shared by every point (UsdSkel's constant
/// interpolation: a rigid binding, a feather on one joint). Weights are used as given: UsdSkel
/// does not renormalise them either.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Influences {
    pub per_point: usize,
    pub joints: Vec<u32>,
    pub weights: Vec<f32>,
}

impl Influences {
    /// Every point bound to one joint alone.
    pub fn rigid(joint: u32) -> Influences {
        Influences { per_point: 1, joints: vec![joint], weights: vec![1.0] }
    }

    /// Whether one block of influences serves every point.
    pub fn is_shared(&self) -> bool {
        self.joints.len() == self.per_point
    }

    /// Checks the lengths against `points` and every joint index against `joints`; returns
    /// what is wrong.
    pub fn check(&self, points: usize, joints: usize) -> Result<(), String> {
        if self.per_point == 0 {
            return Err("0 influences per point".into());
        }
        let lengths_match = self.is_shared() || self.joints.len() == points * self.per_point;
        if !lengths_match || self.weights.len() != self.joints.len() {
            return Err(format!(
                "{} joint indices and {} weights for {points} points with {} influences each",
                self.joints.len(),
                self.weights.len(),
                self.per_point
            ));
        }
        if let Some(&bad) = self.joints.iter().find(|&&j| j as usize >= joints) {
            return Err(format!("joint index {bad} out of range ({joints} joints)"));
        }
        if self.weights.iter().any(|w| !w.is_finite()) {
            return Err("a joint weight is not finite".into());
        }
        Ok(())
    }

    fn of_point(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let k = self.per_point;
        let i = if self.is_shared() { 0 } else { i };
        self.joints[i * k..(i + 1) * k]
            .iter()
            .zip(&self.weights[i * k..(i + 1) * k])
            .map(|(&j, &w)| (j as usize, f64::from(w)))
    }
}

/// Linear blend skinning: each rest point (mesh space) through `geom_bind`, then the weighted
/// sum of its joints' `xforms` ([`skinning_transforms`], premultiplied by the skeleton's
/// local-to-world to get world points). `influences` must pass [`Influences::check`].
pub fn skin_points(rest: &[Vec3], geom_bind: DMat4, influences: &Influences, xforms: &[DMat4]) -> Vec<DVec3> {
    rest.par_iter()
        .enumerate()
        .map(|(i, &p)| {
            let bound = geom_bind.transform_point3(p.as_dvec3());
            influences.of_point(i).map(|(j, w)| xforms[j].transform_point3(bound) * w).sum()
        })
        .collect()
}

/// Normals through the same blend: each joint's inverse-transpose, weighted, applied to the
/// rest normal under geomBind's inverse-transpose, then normalised (UsdSkel's normal skinning).
pub fn skin_normals(rest: &[Vec3], geom_bind: DMat4, influences: &Influences, xforms: &[DMat4]) -> Vec<Vec3> {
    let normal_matrix = |m: &DMat4| DMat3::from_mat4(*m).inverse().transpose();
    let joints: Vec<DMat3> = xforms.iter().map(normal_matrix).collect();
    let bind = normal_matrix(&geom_bind);
    rest.par_iter()
        .enumerate()
        .map(|(i, &n)| {
            let bound = bind * n.as_dvec3();
            let blended: DVec3 = influences.of_point(i).map(|(j, w)| joints[j] * bound * w).sum();
            blended.normalize_or_zero().as_vec3()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-6
    }

    /// A chain of three joints one metre apart along +Z, bound at rest.
    fn chain() -> (Vec<Option<usize>>, Vec<DMat4>, Vec<DMat4>) {
        let parents = vec![None, Some(0), Some(1)];
        let rest: Vec<DMat4> = [0.0, 1.0, 1.0].iter().map(|&z| DMat4::from_translation(DVec3::Z * z)).collect();
        let bind = forward_kinematics(&parents, &rest);
        (parents, rest, bind)
    }

    #[test]
    fn forward_kinematics_composes_parents_first() {
        let (parents, _, bind) = chain();
        assert!(close(bind[2].transform_point3(DVec3::ZERO), DVec3::new(0.0, 0.0, 2.0)));
        let bend = DMat4::from_rotation_x(std::f64::consts::FRAC_PI_2);
        let local = vec![DMat4::IDENTITY, DMat4::from_translation(DVec3::Z) * bend, DMat4::from_translation(DVec3::Z)];
        let world = forward_kinematics(&parents, &local);
        // The bend at joint 1 swings joint 2 from +Z to -Y of joint 1.
        assert!(close(world[2].transform_point3(DVec3::ZERO), DVec3::new(0.0, -1.0, 1.0)));
    }

    #[test]
    fn parents_after_children_are_refused() {
        assert!(check_parents(&[None, Some(0), Some(1)]).is_ok());
        assert!(check_parents(&[Some(1), None]).unwrap_err().contains("joint 0"));
        assert!(check_parents(&[None, Some(1)]).is_err());
    }

    #[test]
    fn the_rest_pose_leaves_points_where_geom_bind_puts_them() {
        let (_, _, bind) = chain();
        let xforms = skinning_transforms(&bind, &bind);
        let geom_bind = DMat4::from_translation(DVec3::new(0.0, 0.0, 0.5));
        let rest = [Vec3::new(0.2, 0.0, 0.0), Vec3::new(0.0, 0.2, 1.4)];
        let influences = Influences { per_point: 2, joints: vec![0, 1, 1, 2], weights: vec![0.5, 0.5, 0.3, 0.7] };
        influences.check(2, 3).unwrap();
        let out = skin_points(&rest, geom_bind, &influences, &xforms);
        assert!(close(out[0], DVec3::new(0.2, 0.0, 0.5)));
        assert!(close(out[1], DVec3::new(0.0, 0.2, 1.9)));
    }

    #[test]
    fn weights_blend_the_joints_transforms() {
        let (parents, rest, bind) = chain();
        let mut local = rest.clone();
        local[0] = DMat4::from_translation(DVec3::X * 2.0);
        let world = forward_kinematics(&parents, &local);
        let mut xforms = skinning_transforms(&world, &bind);
        // Joint 1 stays (its own world moved too; undo that for a pure blend test).
        xforms[1] = DMat4::IDENTITY;
        let influences = Influences { per_point: 2, joints: vec![0, 1], weights: vec![0.25, 0.75] };
        let out = skin_points(&[Vec3::ZERO], DMat4::IDENTITY, &influences, &xforms);
        assert!(close(out[0], DVec3::new(0.5, 0.0, 0.0)));
    }

    #[test]
    fn normals_turn_with_their_joint_and_ignore_translation() {
        let xforms = [DMat4::from_translation(DVec3::splat(5.0)) * DMat4::from_rotation_z(std::f64::consts::FRAC_PI_2)];
        let influences = Influences { per_point: 1, joints: vec![0], weights: vec![1.0] };
        let out = skin_normals(&[Vec3::X], DMat4::IDENTITY, &influences, &xforms);
        assert!((out[0] - Vec3::Y).length() < 1e-6);
        // A non-uniform scale bends normals by the inverse transpose, not the matrix itself.
        let squash = [DMat4::from_scale(DVec3::new(1.0, 4.0, 1.0))];
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        let out = skin_normals(&[n], DMat4::IDENTITY, &influences, &squash);
        assert!((out[0] - Vec3::new(4.0, 1.0, 0.0).normalize()).length() < 1e-6);
    }

    #[test]
    fn joint_trs_is_scale_then_rotate_then_translate() {
        let trs = JointTrs {
            translation: Vec3::new(1.0, 0.0, 0.0),
            rotation: Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            scale: Vec3::splat(2.0),
        };
        let p = trs.matrix().transform_point3(DVec3::X);
        assert!((p - DVec3::new(1.0, 2.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn a_rigid_binding_moves_every_point_with_its_joint() {
        let influences = Influences::rigid(1);
        influences.check(3, 2).unwrap();
        let xforms = [DMat4::IDENTITY, DMat4::from_translation(DVec3::Y)];
        let out = skin_points(&[Vec3::ZERO, Vec3::X, Vec3::Z], DMat4::IDENTITY, &influences, &xforms);
        assert!(close(out[1], DVec3::new(1.0, 1.0, 0.0)) && close(out[2], DVec3::new(0.0, 1.0, 1.0)));
    }

    #[test]
    fn bad_influences_say_what_is_wrong() {
        let influences = Influences { per_point: 2, joints: vec![0, 3], weights: vec![0.5, 0.5] };
        assert_eq!(influences.check(1, 3).unwrap_err(), "joint index 3 out of range (3 joints)");
        let short = Influences { per_point: 2, joints: vec![0, 1, 0], weights: vec![0.5; 3] };
        assert!(short.check(2, 4).unwrap_err().contains("for 2 points"));
    }
}
