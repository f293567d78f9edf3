//! What ground truth sees of a stage at one time code: every renderable as an object with a
//! stable id, meshes in world space (skinned ones posed by UsdSkel's linear blend skinning),
//! exact spheres, and instancers kept as prototypes plus transforms (never flattened).

use std::collections::BTreeMap;

use glam::{DMat4, Mat4, Vec3};
use strata_usd::{ComposedStage, UsdError};

/// One renderable: a prim, or one PointInstancer instance (by its `ids` entry).
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub path: String,
    pub instance: Option<i64>,
    pub class: String,
    pub generator: String,
    /// Stable id: a hash of the path (and instance id), so it survives reruns and seeds.
    pub id: u32,
}

pub struct MeshObject {
    pub object: u32,
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

pub struct SphereObject {
    pub object: u32,
    pub to_world: DMat4,
    pub radius: f64,
}

pub struct Prototype {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub bounds: (Vec3, Vec3),
    /// For a closed, consistently oriented surface: +1 if its triangles wind counter-clockwise
    /// seen from outside, -1 if clockwise. Seen from outside, such a surface's back faces are
    /// always hidden by its front faces, so the raster may skip them.
    pub closed_winding: Option<f32>,
}

pub struct Instance {
    pub object: u32,
    pub proto: u32,
    pub transform: Mat4,
}

pub struct InstancerObject {
    pub prototypes: Vec<Prototype>,
    pub instances: Vec<Instance>,
}

#[derive(Default)]
pub struct Scene {
    pub objects: Vec<Object>,
    pub meshes: Vec<MeshObject>,
    pub spheres: Vec<SphereObject>,
    pub instancers: Vec<InstancerObject>,
    /// Per-point velocities, m per time code, of the meshes (by index) that author them: a
    /// liquid surface, whose points stay where they are while its water moves.
    pub mesh_velocities: BTreeMap<u32, Vec<Vec3>>,
}

/// Where an object's geometry lives in a [`Scene`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    Mesh(u32),
    Sphere(u32),
    Instance { instancer: u32, index: u32 },
}

impl Scene {
    /// Everything renderable on the stage at time code `time`; with `particles`, each particle
    /// of a `UsdGeom.Points` too, as an exact sphere of its width (an object per particle id).
    pub fn load(stage: &ComposedStage, time: f64, particles: bool) -> Result<Scene, UsdError> {
        let mut scene = Scene::default();
        let mut velocities: BTreeMap<String, Vec<Vec3>> =
            stage.mesh_velocities_at("/", Some(time))?.into_iter().collect();
        for m in stage.meshes_at("/", Some(time))? {
            if let Some(v) = velocities.remove(&m.path).filter(|v| v.len() == m.mesh.positions.len()) {
                scene.mesh_velocities.insert(scene.meshes.len() as u32, v);
            }
            let object = scene.add_object(m.path, None, m.class, m.generator);
            scene.meshes.push(MeshObject { object, positions: m.mesh.positions, triangles: m.mesh.triangles });
        }
        // Skinned meshes come posed: the same triangles at every frame, so flow follows the
        // skeletal motion triangle for triangle.
        for m in stage.skinned_meshes_at("/", Some(time))? {
            let positions = m.posed().into_iter().map(|p| p.as_vec3()).collect();
            let object = scene.add_object(m.path, None, m.class, m.generator);
            scene.meshes.push(MeshObject { object, positions, triangles: m.rest.triangles });
        }
        for s in stage.spheres_at("/", Some(time))? {
            let object = scene.add_object(s.path, None, s.class, s.generator);
            scene.spheres.push(SphereObject { object, to_world: s.to_world, radius: s.radius });
        }
        let mut instancers = stage.instancers_at("/", Some(time))?;
        // Windy leaves are particles drawn as their own surfaces: with `particles` they come
        // in as instancers, not as spheres.
        let mut leaves = Vec::new();
        if particles {
            let found = stage.precipitation_instancers_at("/", Some(time))?;
            leaves = found.iter().map(|i| i.path.clone()).collect();
            instancers.extend(found);
        }
        for inst in instancers {
            let prototypes = inst.prototypes.into_iter().map(|(_, parts)| Prototype::merge(parts)).collect();
            let mut instances = Vec::with_capacity(inst.ids.len());
            for ((&proto, &transform), &id) in inst.proto_indices.iter().zip(&inst.transforms).zip(&inst.ids) {
                let object = scene.add_object(inst.path.clone(), Some(id), inst.class.clone(), inst.generator.clone());
                instances.push(Instance { object, proto: proto as u32, transform });
            }
            scene.instancers.push(InstancerObject { prototypes, instances });
        }
        if particles {
            for set in stage.points_at("/", Some(time))?.into_iter().filter(|s| !leaves.contains(&s.path)) {
                for ((&p, &w), &id) in set.positions.iter().zip(&set.widths).zip(&set.ids) {
                    let object = scene.add_object(set.path.clone(), Some(id), set.class.clone(), String::new());
                    let to_world = DMat4::from_translation(p.as_dvec3());
                    scene.spheres.push(SphereObject { object, to_world, radius: 0.5 * f64::from(w) });
                }
            }
        }
        scene.assign_ids();
        Ok(scene)
    }

    fn add_object(&mut self, path: String, instance: Option<i64>, class: String, generator: String) -> u32 {
        self.objects.push(Object { path, instance, class, generator, id: 0 });
        (self.objects.len() - 1) as u32
    }

    /// Hash ids; the rare collision is resolved by rehashing the later key (in key order) with
    /// a salt, so the result depends only on the set of objects.
    pub fn assign_ids(&mut self) {
        let mut order: Vec<usize> = (0..self.objects.len()).collect();
        order.sort_by(|&a, &b| {
            let (oa, ob) = (&self.objects[a], &self.objects[b]);
            (&oa.path, oa.instance).cmp(&(&ob.path, ob.instance))
        });
        let mut taken = std::collections::HashSet::new();
        for i in order {
            let o = &self.objects[i];
            let mut salt = 0u32;
            let id = loop {
                let id = object_id(&o.path, o.instance, salt);
                if taken.insert(id) {
                    break id;
                }
                salt += 1;
            };
            self.objects[i].id = id;
        }
    }

    /// Object index by (path, instance), for matching objects across frames.
    pub fn index(&self) -> BTreeMap<(&str, Option<i64>), u32> {
        self.objects.iter().enumerate().map(|(i, o)| ((o.path.as_str(), o.instance), i as u32)).collect()
    }

    /// Where each object's geometry is, by object index.
    pub fn shapes(&self) -> Vec<Shape> {
        let mut shapes = vec![Shape::Mesh(0); self.objects.len()];
        for (i, m) in self.meshes.iter().enumerate() {
            shapes[m.object as usize] = Shape::Mesh(i as u32);
        }
        for (i, s) in self.spheres.iter().enumerate() {
            shapes[s.object as usize] = Shape::Sphere(i as u32);
        }
        for (k, inst) in self.instancers.iter().enumerate() {
            for (i, instance) in inst.instances.iter().enumerate() {
                shapes[instance.object as usize] = Shape::Instance { instancer: k as u32, index: i as u32 };
            }
        }
        shapes
    }

    /// Triangle `t` of object `shape` in world space (f64), or `None` for spheres.
    pub fn world_triangle(&self, shape: Shape, t: u32) -> Option<[glam::DVec3; 3]> {
        match shape {
            Shape::Mesh(m) => {
                let mesh = &self.meshes[m as usize];
                let tri = mesh.triangles.get(t as usize)?;
                Some(tri.map(|i| mesh.positions[i as usize].as_dvec3()))
            }
            Shape::Instance { instancer, index } => {
                let inst = &self.instancers[instancer as usize];
                let instance = &inst.instances[index as usize];
                let proto = &inst.prototypes[instance.proto as usize];
                let tri = proto.triangles.get(t as usize)?;
                let m = instance.transform.as_dmat4();
                Some(tri.map(|i| m.transform_point3(proto.positions[i as usize].as_dvec3())))
            }
            Shape::Sphere(_) => None,
        }
    }

    /// World-space axis-aligned bounds of an object.
    pub fn world_bounds(&self, shape: Shape) -> Option<(glam::DVec3, glam::DVec3)> {
        let fold = |pts: &mut dyn Iterator<Item = glam::DVec3>| {
            pts.fold(None, |acc: Option<(glam::DVec3, glam::DVec3)>, p| {
                Some(acc.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))))
            })
        };
        match shape {
            Shape::Mesh(m) => fold(&mut self.meshes[m as usize].positions.iter().map(|p| p.as_dvec3())),
            Shape::Instance { instancer, index } => {
                let inst = &self.instancers[instancer as usize];
                let instance = &inst.instances[index as usize];
                let m = instance.transform.as_dmat4();
                let proto = &inst.prototypes[instance.proto as usize];
                fold(&mut proto.positions.iter().map(|p| m.transform_point3(p.as_dvec3())))
            }
            Shape::Sphere(s) => {
                let s = &self.spheres[s as usize];
                fold(&mut cube_corners(s.radius).into_iter().map(|c| s.to_world.transform_point3(c)))
            }
        }
    }

    pub fn triangle_count(&self) -> usize {
        let instanced: usize = self
            .instancers
            .iter()
            .map(|i| i.instances.iter().map(|x| i.prototypes[x.proto as usize].triangles.len()).sum::<usize>())
            .sum();
        self.meshes.iter().map(|m| m.triangles.len()).sum::<usize>() + instanced
    }
}

impl Prototype {
    pub fn merge(parts: Vec<strata_mesh::TriMesh>) -> Prototype {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for part in parts {
            let base = positions.len() as u32;
            triangles.extend(part.triangles.iter().map(|t| t.map(|i| i + base)));
            positions.extend(part.positions);
        }
        let bounds = positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        let closed_winding = closed_winding(&positions, &triangles);
        Prototype { positions, triangles, bounds, closed_winding }
    }
}

/// Whether every directed edge appears exactly once with its reverse also present (closed and
/// consistently oriented), and then which way it winds, by the sign of its volume.
fn closed_winding(positions: &[Vec3], triangles: &[[u32; 3]]) -> Option<f32> {
    let mut edges = std::collections::HashSet::with_capacity(triangles.len() * 3);
    for &[a, b, c] in triangles {
        for e in [(a, b), (b, c), (c, a)] {
            if !edges.insert(e) {
                return None;
            }
        }
    }
    if triangles.is_empty() || edges.iter().any(|&(a, b)| !edges.contains(&(b, a))) {
        return None;
    }
    let volume: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize].as_dvec3());
            a.dot(b.cross(c))
        })
        .sum();
    (volume != 0.0).then_some(volume.signum() as f32)
}

pub(crate) fn cube_corners(half: f64) -> [glam::DVec3; 8] {
    std::array::from_fn(|k| {
        glam::DVec3::new(
            if k & 1 == 0 { -half } else { half },
            if k & 2 == 0 { -half } else { half },
            if k & 4 == 0 { -half } else { half },
        )
    })
}

/// FNV-1a 32 of the path, then of the instance id and salt; 0 is kept for "nothing".
pub fn object_id(path: &str, instance: Option<i64>, salt: u32) -> u32 {
    let mut h: u32 = 0x811C_9DC5;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u32::from(b)).wrapping_mul(0x0100_0193);
        }
    };
    eat(path.as_bytes());
    if let Some(i) = instance {
        eat(b"#");
        eat(&i.to_le_bytes());
    }
    if salt > 0 {
        eat(&salt.to_le_bytes());
    }
    if h == 0 { 1 } else { h }
}

/// The id of a semantic class (0 for none): FNV-1a 32 of its name, the same in every scene.
pub fn class_id(class: &str) -> u32 {
    if class.is_empty() { 0 } else { object_id(class, None, 0) }
}
