//! Skeletons (UsdSkel's joint tree with rest and bind transforms), skin weights, poses.

use glam::{DMat4, DQuat, DVec3, Quat, Vec3};
use strata_mesh::skin::forward_kinematics;

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// A UsdSkel joint path: "root", "root/body_0", "root/body_0/body_1", ...
    pub name: String,
    pub parent: Option<usize>,
    /// Relative to the parent, in the rest pose (the bind pose here).
    pub rest_local: DMat4,
    /// Skeleton space in the bind pose.
    pub bind_world: DMat4,
}

/// Joints in order, every parent before its children.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skeleton {
    pub joints: Vec<Joint>,
}

/// One frame's joint-local transforms, in skeleton order (UsdSkel's SkelAnimation sample).
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub time: f64,
    pub translations: Vec<Vec3>,
    pub rotations: Vec<Quat>,
    pub scales: Vec<Vec3>,
}

impl Skeleton {
    /// The rest pose as a [`Pose`].
    pub fn rest_pose(&self, time: f64) -> Pose {
        let mut pose = Pose { time, translations: Vec::new(), rotations: Vec::new(), scales: Vec::new() };
        for j in &self.joints {
            let (s, r, t) = j.rest_local.to_scale_rotation_translation();
            pose.translations.push(t.as_vec3());
            pose.rotations.push(r.as_quat());
            pose.scales.push(s.as_vec3());
        }
        pose
    }

    /// Forward kinematics: every joint's skeleton-space transform in `pose`.
    pub fn world(&self, pose: &Pose) -> Vec<DMat4> {
        let parents: Vec<Option<usize>> = self.joints.iter().map(|j| j.parent).collect();
        let local: Vec<DMat4> = (0..self.joints.len())
            .map(|i| {
                DMat4::from_scale_rotation_translation(
                    pose.scales[i].as_dvec3(),
                    pose.rotations[i].as_dquat(),
                    pose.translations[i].as_dvec3(),
                )
            })
            .collect();
        forward_kinematics(&parents, &local)
    }

    pub fn find(&self, name_tail: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name.rsplit('/').next() == Some(name_tail))
    }
}

/// A rigid transform from a position and a rotation.
pub fn rigid(rotation: DQuat, position: DVec3) -> DMat4 {
    DMat4::from_rotation_translation(rotation, position)
}
