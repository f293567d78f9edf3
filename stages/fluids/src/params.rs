//! The `[fluids]` preset section: which flow a scene has, where, at what resolution, and the
//! liquid parameters of the supplement's Table 5 (viscosity, viscosity exponent, surface
//! tension, flow amount, inflow velocity, spray particle scale, FLIP ratio, vorticity).

use serde::{Deserialize, Serialize};
use strata_core::preset::{Params, Visitor};
use strata_fluids::{FlowParams, SmokeParams, WhitewaterParams};

/// What flows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlowKind {
    /// Nothing: the stage writes an empty layer.
    #[default]
    None,
    /// The terrain's river: an inflow upstream, its still water held downstream.
    River,
    /// Water poured at the top of a slope, finding its own way down (a tilted river, cascades).
    Slope,
    /// Lava welling from a vent.
    Lava,
}

impl FlowKind {
    pub const NAMES: &'static [&'static str] = &["none", "river", "slope", "lava"];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidsParams {
    pub kind: FlowKind,
    /// Chance that a seed has the flow.
    pub chance: f64,
    /// Frames with time samples in a still (motion blur and flow look one frame on).
    pub frames: i64,
    /// Side of a simulation cell, m: the resolution knob (cost grows as its inverse cube).
    pub cell: f64,
    /// The simulated region: along the flow and across it, m.
    pub length: f64,
    pub width: f64,
    /// Centre of the region from the camera along its view (0: where it first sees water), m.
    pub distance: f64,
    /// Flow amount: the inflow's discharge, m^3/s.
    pub flow_amount: f64,
    /// Velocity coord: the speed the inflow enters at, m/s.
    pub inflow_speed: f64,
    /// Manning roughness of the bed, s/m^(1/3).
    pub manning: f64,
    pub viscosity: f64,
    pub viscosity_exponent: f64,
    /// Bingham yield stress over density, m^2/s^2 (lava's crust holds it back).
    pub yield_stress: f64,
    pub vorticity: f64,
    /// The settle: simulated from rest for at least `settle_min` seconds and until the flow
    /// changes by less than `settle_tolerance` m/s per second, at most `settle_max` seconds
    /// (a lava flow that never settles is as old as `settle_min` says).
    pub settle_min: f64,
    pub settle_max: f64,
    pub settle_tolerance: f64,
    /// Steps per simulated second past which the run counts as blown up (the CFL condition
    /// asking for ever shorter steps).
    pub max_steps_per_second: f64,
    pub whitewater: WhitewaterChoice,
    pub fire: PlumeChoice<Fire>,
    pub smoke: PlumeChoice<SmokeOnly>,
}

impl Default for FluidsParams {
    fn default() -> Self {
        FluidsParams {
            kind: FlowKind::None,
            chance: 1.0,
            frames: 2,
            cell: 0.5,
            length: 160.0,
            width: 80.0,
            distance: 0.0,
            flow_amount: 40.0,
            inflow_speed: 1.0,
            manning: 0.03,
            viscosity: 1.0,
            viscosity_exponent: 6.0,
            yield_stress: 0.0,
            vorticity: 0.3,
            settle_min: 5.0,
            settle_max: 90.0,
            settle_tolerance: 0.01,
            max_steps_per_second: 20_000.0,
            whitewater: WhitewaterChoice::default(),
            fire: PlumeChoice::default(),
            smoke: PlumeChoice::default(),
        }
    }
}

impl FluidsParams {
    pub fn flow(&self) -> FlowParams {
        FlowParams {
            manning: self.manning,
            viscosity: self.viscosity,
            viscosity_exponent: self.viscosity_exponent,
            yield_stress: self.yield_stress,
            vorticity: self.vorticity,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WhitewaterChoice {
    pub enabled: bool,
    pub rate: f64,
    pub surface_tension: f64,
    pub spray_particle_scale: f64,
    pub flip_ratio: f64,
    pub lifetime: f64,
    pub max_particles: i64,
}

impl Default for WhitewaterChoice {
    fn default() -> Self {
        WhitewaterChoice {
            enabled: true,
            rate: 30.0,
            surface_tension: 0.072,
            spray_particle_scale: 0.015,
            flip_ratio: 0.9,
            lifetime: 3.0,
            max_particles: 60_000,
        }
    }
}

impl WhitewaterChoice {
    pub fn params(&self) -> WhitewaterParams {
        WhitewaterParams {
            rate: self.rate,
            surface_tension: self.surface_tension,
            spray_particle_scale: self.spray_particle_scale,
            flip_ratio: self.flip_ratio,
            lifetime: self.lifetime,
            max_particles: self.max_particles.max(0) as usize,
        }
    }
}

impl Params for FluidsParams {
    fn visit(&self, v: &mut dyn Visitor) {
        v.choice(
            "kind",
            self.kind.name(),
            FlowKind::NAMES,
            "what flows: none, the terrain's river, water down a slope, lava",
        );
        v.number("chance", self.chance, 0.0..=1.0, "chance that a seed has the flow");
        v.integer("frames", self.frames, 0..=10_000, "frames with time samples in a still (0 or 1: none)");
        v.number("cell", self.cell, 0.05..=10.0, "side of a simulation cell, m (the resolution knob)");
        v.number("length", self.length, 4.0..=5000.0, "the simulated region along the flow, m");
        v.number("width", self.width, 4.0..=5000.0, "the simulated region across the flow, m");
        v.number(
            "distance",
            self.distance,
            0.0..=5000.0,
            "region centre from the camera along its view, m (0: the first water it sees)",
        );
        v.number("flow_amount", self.flow_amount, 0.0..=10_000.0, "flow amount: the inflow's discharge, m^3/s");
        v.number("inflow_speed", self.inflow_speed, 0.0..=20.0, "velocity coord: the inflow's speed, m/s");
        v.number("manning", self.manning, 0.0..=0.2, "Manning roughness of the bed, s/m^(1/3)");
        v.number(
            "viscosity",
            self.viscosity,
            0.0..=10.0,
            "viscosity base: nu = viscosity * 10^-viscosity_exponent m^2/s",
        );
        v.number(
            "viscosity_exponent",
            self.viscosity_exponent,
            -6.0..=10.0,
            "viscosity exponent (water 6, lava -2 to -4)",
        );
        v.number("yield_stress", self.yield_stress, 0.0..=1000.0, "Bingham yield stress over density, m^2/s^2");
        v.number("vorticity", self.vorticity, 0.0..=2.0, "vorticity confinement: keeps eddies spinning");
        v.number("settle_min", self.settle_min, 0.0..=3600.0, "shortest settle from rest before the first frame, s");
        v.number("settle_max", self.settle_max, 0.0..=3600.0, "longest settle from rest before the first frame, s");
        v.number(
            "settle_tolerance",
            self.settle_tolerance,
            1e-5..=1.0,
            "settled when the flow changes less, m/s per s",
        );
        v.number(
            "max_steps_per_second",
            self.max_steps_per_second,
            1.0..=1e6,
            "steps per simulated second past which the run has blown up",
        );
        v.rule("settle_min", self.settle_min <= self.settle_max, "at most settle_max");
        v.section("whitewater", &self.whitewater);
        v.section("fire", &self.fire);
        v.section("smoke", &self.smoke);
    }
}

impl Params for WhitewaterChoice {
    fn visit(&self, v: &mut dyn Visitor) {
        v.flag("enabled", self.enabled, "foam and spray particles where the water is white");
        v.number("rate", self.rate, 0.0..=10_000.0, "particles per m^2 per s where the water is fully white");
        v.number("surface_tension", self.surface_tension, 0.001..=1.0, "surface tension, N/m (higher: less spray)");
        v.number(
            "spray_particle_scale",
            self.spray_particle_scale,
            0.001..=0.5,
            "spray droplet diameter, m (foam: twice)",
        );
        v.number(
            "flip_ratio",
            self.flip_ratio,
            0.0..=1.0,
            "FLIP ratio: share of its own velocity a particle keeps per second",
        );
        v.number("lifetime", self.lifetime, 0.1..=60.0, "seconds a foam fleck lives");
        v.integer("max_particles", self.max_particles, 0..=2_000_000, "most particles alive at once");
    }
}

/// Which plume a [`PlumeChoice`] is: its defaults (a table gives only what it changes).
pub trait PlumeKind {
    fn defaults() -> PlumeChoice<Self>
    where
        Self: Sized;
}

#[derive(Clone, Debug, PartialEq)]
pub struct Fire;
#[derive(Clone, Debug, PartialEq)]
pub struct SmokeOnly;

/// A fire or a smoke plume (`[fluids.fire]`, `[fluids.smoke]`): where, how big, how old, and
/// Table 5's fire and smoke parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default, bound = "K: PlumeKind")]
pub struct PlumeChoice<K: PlumeKind> {
    pub chance: f64,
    /// From the camera along its view, and to its left, m.
    pub distance: f64,
    pub offset: f64,
    /// Radius of the burning or smoking ground, m.
    pub radius: f64,
    /// Half the box's height (its width), m; voxels along its height.
    pub extent: f64,
    pub voxels: i64,
    /// Seconds it has burnt before the first frame.
    pub age: f64,
    pub max_temp: f64,
    pub gas_heat: f64,
    pub buoyancy: f64,
    pub burn_rate: f64,
    pub flame_vorticity: f64,
    pub smoke_vorticity: f64,
    pub dissolve_speed: f64,
    pub noise_scale: f64,
    pub noise_strength: f64,
    /// Turbulence strength and scale in Table 5 are the noise's; the laminar wind is this.
    pub wind_speed: f64,
    pub wind_direction_deg: f64,
    /// Fuel and smoke emitted per second per voxel of the emitter.
    pub fuel: f64,
    pub smoke: f64,
    /// Extinction at density 1, 1/m, and the soot's single-scattering albedo.
    pub extinction: f64,
    pub albedo: f64,
    /// Surface emission: blackbody intensity of the hot gas (0: no glow).
    pub surface_emission: f64,
    #[serde(skip)]
    kind: std::marker::PhantomData<K>,
}

impl PlumeKind for Fire {
    fn defaults() -> PlumeChoice<Fire> {
        PlumeChoice {
            chance: 0.0,
            distance: 12.0,
            offset: 0.0,
            radius: 0.6,
            extent: 3.0,
            voxels: 48,
            age: 4.0,
            max_temp: 1800.0,
            gas_heat: 3.0,
            buoyancy: 12.0,
            burn_rate: 3.0,
            flame_vorticity: 0.6,
            smoke_vorticity: 0.2,
            dissolve_speed: 0.15,
            noise_scale: 1.0,
            noise_strength: 1.5,
            wind_speed: 0.5,
            wind_direction_deg: 0.0,
            fuel: 4.0,
            smoke: 0.3,
            extinction: 3.0,
            albedo: 0.3,
            surface_emission: 8.0,
            kind: std::marker::PhantomData,
        }
    }
}

impl PlumeKind for SmokeOnly {
    fn defaults() -> PlumeChoice<SmokeOnly> {
        let f = Fire::defaults();
        PlumeChoice {
            distance: 20.0,
            offset: 6.0,
            radius: 1.0,
            extent: 6.0,
            age: 6.0,
            buoyancy: 6.0,
            fuel: 0.0,
            smoke: 1.5,
            extinction: 1.5,
            albedo: 0.6,
            surface_emission: 0.0,
            kind: std::marker::PhantomData,
            ..f.retyped()
        }
    }
}

impl<K: PlumeKind> PlumeChoice<K> {
    /// The same values for another kind.
    pub fn retyped<L: PlumeKind>(self) -> PlumeChoice<L> {
        let PlumeChoice {
            chance,
            distance,
            offset,
            radius,
            extent,
            voxels,
            age,
            max_temp,
            gas_heat,
            buoyancy,
            burn_rate,
            flame_vorticity,
            smoke_vorticity,
            dissolve_speed,
            noise_scale,
            noise_strength,
            wind_speed,
            wind_direction_deg,
            fuel,
            smoke,
            extinction,
            albedo,
            surface_emission,
            kind: _,
        } = self;
        PlumeChoice {
            chance,
            distance,
            offset,
            radius,
            extent,
            voxels,
            age,
            max_temp,
            gas_heat,
            buoyancy,
            burn_rate,
            flame_vorticity,
            smoke_vorticity,
            dissolve_speed,
            noise_scale,
            noise_strength,
            wind_speed,
            wind_direction_deg,
            fuel,
            smoke,
            extinction,
            albedo,
            surface_emission,
            kind: std::marker::PhantomData,
        }
    }

    pub fn params(&self) -> SmokeParams {
        let w = self.wind_direction_deg.to_radians();
        SmokeParams {
            max_temp: self.max_temp,
            gas_heat: self.gas_heat,
            buoyancy: self.buoyancy,
            burn_rate: self.burn_rate,
            flame_vorticity: self.flame_vorticity,
            smoke_vorticity: self.smoke_vorticity,
            dissolve_speed: self.dissolve_speed,
            noise_scale: self.noise_scale,
            noise_strength: self.noise_strength,
            wind: (self.wind_speed * libm::cos(w), self.wind_speed * libm::sin(w)),
            fuel: self.fuel,
            smoke: self.smoke,
        }
    }
}

impl<K: PlumeKind> Default for PlumeChoice<K> {
    fn default() -> Self {
        K::defaults()
    }
}

impl<K: PlumeKind> Params for PlumeChoice<K> {
    fn visit(&self, v: &mut dyn Visitor) {
        v.number("chance", self.chance, 0.0..=1.0, "chance that a seed has it");
        v.number("distance", self.distance, 0.0..=1000.0, "from the camera along its view, m");
        v.number("offset", self.offset, -1000.0..=1000.0, "to the left of the view's line, m");
        v.number("radius", self.radius, 0.05..=50.0, "radius of the burning or smoking ground, m");
        v.number("extent", self.extent, 0.5..=200.0, "the box: half its height, its width, m");
        v.integer("voxels", self.voxels, 8..=512, "voxels along the box's height");
        v.number("age", self.age, 0.0..=600.0, "seconds it has burnt before the first frame");
        v.number("max_temp", self.max_temp, 300.0..=4000.0, "max temp: blackbody temperature of the hottest gas, K");
        v.number("gas_heat", self.gas_heat, 0.0..=10.0, "gas heat: temperature a unit of burnt fuel gives");
        v.number("buoyancy", self.buoyancy, 0.0..=100.0, "buoyancy: upward acceleration per unit temperature, m/s^2");
        v.number("burn_rate", self.burn_rate, 0.0..=100.0, "burn rate: share of the fuel burnt per second");
        v.number("flame_vorticity", self.flame_vorticity, 0.0..=10.0, "flame vorticity: confinement in the flame");
        v.number("smoke_vorticity", self.smoke_vorticity, 0.0..=10.0, "smoke vorticity: confinement in the smoke");
        v.number(
            "dissolve_speed",
            self.dissolve_speed,
            0.0..=10.0,
            "dissolve speed: share of smoke thinning per second",
        );
        v.number("noise_scale", self.noise_scale, 0.05..=100.0, "noise scale: turbulence feature size, m");
        v.number("noise_strength", self.noise_strength, 0.0..=100.0, "noise strength: turbulence acceleration, m/s^2");
        v.number("wind_speed", self.wind_speed, 0.0..=40.0, "laminar wind the plume leans into, m/s");
        v.number("wind_direction_deg", self.wind_direction_deg, -360.0..=360.0, "wind direction, degrees from +x");
        v.number("fuel", self.fuel, 0.0..=100.0, "fuel emitted per second per voxel (0: smoke only)");
        v.number("smoke", self.smoke, 0.0..=100.0, "smoke emitted per second per voxel");
        v.number("extinction", self.extinction, 0.0..=100.0, "extinction at density 1, 1/m");
        v.number("albedo", self.albedo, 0.0..=1.0, "single-scattering albedo of the smoke");
        v.number(
            "surface_emission",
            self.surface_emission,
            0.0..=100.0,
            "surface emission: blackbody intensity of the hot gas",
        );
    }
}
