//! Bivalve shells (scallop, clam, mussel): two mirrored valves hinged at a point, each a
//! fan from the hinge whose radius is scaled by direction (the shell's outline), lifted
//! toward a top point the more the farther from the rim (convexity); after Infinigen's
//! Shells (supplement 7.5.1). Each valve is thin but closed: an outer and an inner surface
//! meeting at the rim. Texture coordinates: u along growth (hinge 0 to rim 1), v along the
//! rim (0..1 from one end of the hinge line to the other), for the `shell` material's
//! growth bands.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Affine3A, Quat, Vec2, Vec3};
use serde::{Deserialize, Serialize};
use strata_core::Seed;
use strata_core::preset::Params;
use strata_mesh::TriMesh;
use strata_plants::{Detail, Plant, Species, geom};

use crate::assemble::{Measure, move_by, part, plant, rest_on_ground, scale_to};
use crate::look::{drawn, material};
use crate::random::{between, signed, unit};
use crate::surface::{face_outward, flip};

/// The shell's longest side lies in this range (metres).
pub const SIZE: (f32, f32) = (0.03, 0.15);

/// How far the inner surface sits below the outer, as a fraction of the valve's lift.
const WALL: f32 = 0.15;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields)]
#[params(no_default)]
pub struct ShellParams {
    /// longest side of the closed shell, metres
    #[param(range = 0.03..=0.15, unit = "m")]
    pub size: f64,
    /// height of the point each valve is lifted toward, over its length
    #[param(range = 0.05..=0.6)]
    pub top_control_height: f64,
    /// that point's distance from the hinge along growth, over the length
    #[param(range = 0.0..=0.8)]
    pub top_control_offset: f64,
    /// how far the valve's middle is pulled toward the top point (convexity)
    #[param(range = 0.2..=1.0)]
    pub shell_interpolation_ratio: f64,
    /// direction from the growth axis where the outline's scale is set, radians
    #[param(range = 0.3..=1.4, unit = "rad")]
    pub shell_float_curve_angle: f64,
    /// outline radius in that direction over a circle's (below 1: elongated)
    #[param(range = 0.3..=1.5)]
    pub shell_float_curve_scale: f64,
    /// height of the ribs radiating from the hinge, over the length
    #[param(range = 0.0..=0.05)]
    pub radial_groove_scale: f64,
    /// ribs across the valve
    #[param(range = 4..=40)]
    pub radial_groove_frequency: i64,
    /// length of the straight hinge line (a scallop's ears), over the length
    #[param(range = 0.2..=1.0)]
    pub hinge_length: f64,
    /// how far the ears reach from the hinge line, over the length
    #[param(range = 0.05..=0.4)]
    pub hinge_width: f64,
    /// opening between the two valves, radians
    #[param(range = 0.0..=1.2, unit = "rad")]
    pub angle_between_shells: f64,
}

pub fn scallop() -> Species<ShellParams> {
    Species {
        name: "scallop",
        class: "shell",
        description: "a scallop shell: two ribbed, fan-shaped valves with ears at the hinge",
        params: ShellParams {
            size: 0.08,
            top_control_height: 0.22,
            top_control_offset: 0.3,
            shell_interpolation_ratio: 0.6,
            shell_float_curve_angle: 1.0,
            shell_float_curve_scale: 1.15,
            radial_groove_scale: 0.02,
            radial_groove_frequency: 18,
            hinge_length: 0.85,
            hinge_width: 0.2,
            angle_between_shells: 0.3,
        },
        build: |p, seed, detail| build(p, seed, detail, &SCALLOP_COLOURS),
    }
}

pub fn clam() -> Species<ShellParams> {
    Species {
        name: "clam",
        class: "shell",
        description: "a clam shell: two smooth, rounded, deeply convex valves",
        params: ShellParams {
            size: 0.05,
            top_control_height: 0.42,
            top_control_offset: 0.25,
            shell_interpolation_ratio: 0.65,
            shell_float_curve_angle: 1.1,
            shell_float_curve_scale: 1.2,
            radial_groove_scale: 0.003,
            radial_groove_frequency: 30,
            hinge_length: 0.3,
            hinge_width: 0.08,
            angle_between_shells: 0.15,
        },
        build: |p, seed, detail| build(p, seed, detail, &CLAM_COLOURS),
    }
}

pub fn mussel() -> Species<ShellParams> {
    Species {
        name: "mussel",
        class: "shell",
        description: "a mussel shell: two elongated, dark valves hinged at the narrow end",
        params: ShellParams {
            size: 0.07,
            top_control_height: 0.3,
            top_control_offset: 0.35,
            shell_interpolation_ratio: 0.6,
            shell_float_curve_angle: 0.9,
            shell_float_curve_scale: 0.5,
            radial_groove_scale: 0.002,
            radial_groove_frequency: 24,
            hinge_length: 0.2,
            hinge_width: 0.06,
            angle_between_shells: 0.1,
        },
        build: |p, seed, detail| build(p, seed, detail, &MUSSEL_COLOURS),
    }
}

/// Colour ramps (linear albedo) a shell's colour is drawn from.
const SCALLOP_COLOURS: [Vec3; 4] =
    [Vec3::new(0.62, 0.5, 0.38), Vec3::new(0.6, 0.25, 0.1), Vec3::new(0.5, 0.12, 0.1), Vec3::new(0.55, 0.35, 0.4)];
const CLAM_COLOURS: [Vec3; 3] = [Vec3::new(0.6, 0.55, 0.45), Vec3::new(0.45, 0.38, 0.3), Vec3::new(0.5, 0.5, 0.48)];
const MUSSEL_COLOURS: [Vec3; 3] =
    [Vec3::new(0.02, 0.025, 0.045), Vec3::new(0.035, 0.03, 0.025), Vec3::new(0.05, 0.06, 0.09)];

/// One valve's shape in its own frame: hinge at the origin, growth along +y, the hinge
/// line along x, lifted toward +z; lengths in units of the valve's length.
struct Valve {
    curve_angle: f32,
    curve_scale: f32,
    hinge_length: f32,
    hinge_width: f32,
    top: Vec3,
    interpolation: f32,
    groove: f32,
    ribs: f32,
}

impl Valve {
    /// Outline radius in direction `theta` from the growth axis (-pi/2..pi/2): a circle
    /// through the hinge narrowed toward it (the beak), scaled by the float curve, united
    /// with the ears along the hinge.
    fn radius(&self, theta: f32) -> f32 {
        let x = (theta.abs() / self.curve_angle).min(1.0);
        let scale = 1.0 + (self.curve_scale - 1.0) * x * x * (3.0 - 2.0 * x);
        let body = libm::powf(libm::cosf(theta).max(0.0), 1.5) * scale;
        // The ears: a rounded rectangle (a superellipse) along the hinge line, in polar form
        // about the hinge.
        let from_line = FRAC_PI_2 - theta.abs();
        let (s, c) = libm::sincosf(from_line);
        let ears =
            libm::powf(libm::powf(c / (0.5 * self.hinge_length), 4.0) + libm::powf(s / self.hinge_width, 4.0), -0.25);
        body.max(ears)
    }

    /// How far a point is lifted toward the top: nothing at the rim and at the hinge, most
    /// a little way out from the hinge (the umbo), round in between (a dome, not a cone).
    fn lift(u: f32, theta: f32) -> f32 {
        let rise = 1.0 - libm::powf(1.0 - u, 6.0);
        1.1 * libm::sqrtf((1.0 - u * u).max(0.0)) * rise * libm::sqrtf(libm::cosf(theta).max(0.0))
    }

    /// The closed valve: outer and inner surfaces sharing the rim (the apex, the last row
    /// and both ends of the fan).
    fn mesh(&self, rows: usize, columns: usize, ribbed: bool) -> TriMesh {
        let mut mesh = TriMesh::default();
        let point = |u: f32, theta: f32, wall: f32| {
            let (s, c) = libm::sincosf(theta);
            let flat = Vec3::new(s, c, 0.0) * u * self.radius(theta);
            // Lifted fully toward the top point's height, drawn only part way toward it
            // across: drawing points all the way to one point would make a cone.
            let w = self.interpolation * Valve::lift(u, theta) * (1.0 - wall);
            let mut p = flat + (self.top - flat) * Vec3::new(0.3 * w, 0.3 * w, w);
            if ribbed {
                let across = (theta + FRAC_PI_2) / PI;
                p.z += self.groove * libm::powf(u, 0.7) * 0.5 * (1.0 - libm::cosf(TAU * self.ribs * across));
            }
            p
        };
        let theta_of = |j: usize| -FRAC_PI_2 + PI * j as f32 / columns as f32;
        mesh.positions.push(Vec3::ZERO);
        mesh.uvs.push(Vec2::new(0.0, 0.5));
        let mut outer = vec![vec![0u32; columns + 1]; rows + 1];
        let mut inner = outer.clone();
        for wall in [0.0, WALL] {
            for i in 1..=rows {
                for j in 0..=columns {
                    let on_rim = i == rows || j == 0 || j == columns;
                    if wall > 0.0 && on_rim {
                        inner[i][j] = outer[i][j];
                        continue;
                    }
                    let u = i as f32 / rows as f32;
                    let index = mesh.positions.len() as u32;
                    mesh.positions.push(point(u, theta_of(j), wall));
                    mesh.uvs.push(Vec2::new(u, j as f32 / columns as f32));
                    if wall > 0.0 { inner[i][j] = index } else { outer[i][j] = index }
                }
            }
        }
        for (grid, facing) in [(&outer, false), (&inner, true)] {
            let mut face = |t: [u32; 3]| mesh.triangles.push(if facing { [t[0], t[2], t[1]] } else { t });
            for j in 0..columns {
                face([0, grid[1][j + 1], grid[1][j]]);
            }
            for i in 1..rows {
                for j in 0..columns {
                    let (a, b, c, d) = (grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], grid[i + 1][j]);
                    // Along the first column the other diagonal, so that no triangle has
                    // only rim vertices (it would be both surfaces' face at once).
                    if j == 0 {
                        face([a, b, d]);
                        face([b, c, d]);
                    } else {
                        face([a, b, c]);
                        face([a, c, d]);
                    }
                }
            }
        }
        face_outward(&mut mesh);
        mesh
    }
}

fn build(p: &ShellParams, seed: Seed, detail: Detail, colours: &[Vec3]) -> Plant {
    let p = &p.clamped();
    let size = p.size as f32;
    let ribs = p.radial_groove_frequency as u32;
    let valve = Valve {
        curve_angle: p.shell_float_curve_angle as f32,
        curve_scale: p.shell_float_curve_scale as f32,
        hinge_length: p.hinge_length as f32,
        hinge_width: p.hinge_width as f32,
        top: Vec3::new(0.0, p.top_control_offset as f32, p.top_control_height as f32),
        interpolation: p.shell_interpolation_ratio as f32,
        groove: p.radial_groove_scale as f32,
        ribs: ribs as f32,
    };
    let opening = p.angle_between_shells as f32;
    // Ribs are detail: Far keeps the outline and the dome.
    let (rows, columns, ribbed) = match detail {
        Detail::Near => (18, (4 * ribs as usize).max(64), true),
        Detail::Far => (5, 16, false),
    };
    let mut rng = seed.child("shell").rng();
    let one = valve.mesh(rows, columns, ribbed);
    // The second valve is the first mirrored through its rim plane.
    let mut other = geom::transformed(&one, Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0)));
    flip(&mut other);
    other.compute_normals();
    let open = |mesh: &TriMesh, angle: f32| geom::transformed(mesh, Affine3A::from_rotation_x(angle));
    let mut valves = open(&one, 0.5 * opening);
    geom::append(&mut valves, &open(&other, -0.5 * opening));

    let colour = drawn(&mut rng, colours, 0.5, 0.5, 0.1);
    // Older growth near the hinge is a little darker and worn.
    valves.colors = valves.uvs.iter().map(|uv| colour * (0.75 + 0.25 * uv.x)).collect();
    let mut shell = plant([part("Shell", material("shell", colour, 0.45, 0.05), false, valves)]);
    // It rests on the lower valve (level once the opening is undone), turned any way.
    let rest =
        Quat::from_rotation_z(TAU * unit(&mut rng)) * Quat::from_rotation_x(0.5 * opening + 0.05 * signed(&mut rng));
    move_by(&mut shell, Affine3A::from_quat(rest));
    scale_to(&mut shell, Measure::Longest, (size * between(&mut rng, 0.85, 1.15)).clamp(SIZE.0, SIZE.1));
    rest_on_ground(&mut shell);
    shell
}
