//! The `[fluids]` preset section: which flow a scene has, where, at what resolution, and the
//! liquid parameters of the supplement's Table 5 (viscosity, viscosity exponent, surface
//! tension, flow amount, inflow velocity, spray particle scale, FLIP ratio, vorticity).

use serde::{Deserialize, Serialize};
use strata_core::preset::{Choice, Params, Visitor};
use strata_fluids::{FlowParams, SmokeParams, WhitewaterParams};

/// What flows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, Choice)]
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
#[params(rules = Self::rules)]
pub struct FluidsParams {
    /// what flows: none, the terrain's river, water down a slope, lava
    #[param(choice, default = FlowKind::None)]
    pub kind: FlowKind,
    /// chance that a seed has the flow
    #[param(range = 0.0..=1.0, default = 1.0)]
    pub chance: f64,
    /// frames with time samples in a still (0 or 1: none)
    ///
    /// Frames with time samples in a still (motion blur and flow look one frame on).
    #[param(range = 0..=10_000, default = 2)]
    pub frames: i64,
    /// side of a simulation cell, m (the resolution knob)
    ///
    /// Side of a simulation cell, m: the resolution knob (cost grows as its inverse cube).
    #[param(range = 0.05..=10.0, default = 0.5)]
    pub cell: f64,
    /// the simulated region along the flow, m
    #[param(range = 4.0..=5000.0, default = 160.0, unit = "m")]
    pub length: f64,
    /// the simulated region across the flow, m
    #[param(range = 4.0..=5000.0, default = 80.0, unit = "m")]
    pub width: f64,
    /// region centre from the camera along its view, m (0: the first water it sees)
    #[param(range = 0.0..=5000.0, default = 0.0)]
    pub distance: f64,
    /// flow amount: the inflow's discharge, m^3/s
    #[param(range = 0.0..=10_000.0, default = 40.0, unit = "m^3/s")]
    pub flow_amount: f64,
    /// velocity coord: the inflow's speed, m/s
    #[param(range = 0.0..=20.0, default = 1.0, unit = "m/s")]
    pub inflow_speed: f64,
    /// Manning roughness of the bed, s/m^(1/3)
    #[param(range = 0.0..=0.2, default = 0.03)]
    pub manning: f64,
    /// viscosity base: nu = viscosity * 10^-viscosity_exponent m^2/s
    #[param(range = 0.0..=10.0, default = 1.0)]
    pub viscosity: f64,
    /// viscosity exponent (water 6, lava -2 to -4)
    #[param(range = -6.0..=10.0, default = 6.0)]
    pub viscosity_exponent: f64,
    /// Bingham yield stress over density, m^2/s^2
    ///
    /// Bingham yield stress over density, m^2/s^2 (lava's crust holds it back).
    #[param(range = 0.0..=1000.0, default = 0.0)]
    pub yield_stress: f64,
    /// vorticity confinement: keeps eddies spinning
    #[param(range = 0.0..=2.0, default = 0.3)]
    pub vorticity: f64,
    /// shortest settle from rest before the first frame, s
    ///
    /// The settle: simulated from rest for at least `settle_min` seconds and until the flow
    /// changes by less than `settle_tolerance` m/s per second, at most `settle_max` seconds
    /// (a lava flow that never settles is as old as `settle_min` says).
    #[param(range = 0.0..=3600.0, default = 5.0, unit = "s")]
    pub settle_min: f64,
    /// longest settle from rest before the first frame, s
    #[param(range = 0.0..=3600.0, default = 90.0, unit = "s")]
    pub settle_max: f64,
    /// settled when the flow changes less, m/s per s
    #[param(range = 1e-5..=1.0, default = 0.01)]
    pub settle_tolerance: f64,
    /// steps per simulated second past which the run has blown up
    ///
    /// Steps per simulated second past which the run counts as blown up (the CFL condition
    /// asking for ever shorter steps).
    #[param(range = 1.0..=1e6, default = 20_000.0)]
    pub max_steps_per_second: f64,
    #[param(section)]
    pub whitewater: WhitewaterChoice,
    #[param(section)]
    pub fire: PlumeChoice<Fire>,
    #[param(section)]
    pub smoke: PlumeChoice<SmokeOnly>,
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default)]
pub struct WhitewaterChoice {
    /// foam and spray particles where the water is white
    #[param(default = true)]
    pub enabled: bool,
    /// particles per m^2 per s where the water is fully white
    #[param(range = 0.0..=10_000.0, default = 30.0)]
    pub rate: f64,
    /// surface tension, N/m (higher: less spray)
    #[param(range = 0.001..=1.0, default = 0.072)]
    pub surface_tension: f64,
    /// spray droplet diameter, m (foam: twice)
    #[param(range = 0.001..=0.5, default = 0.015)]
    pub spray_particle_scale: f64,
    /// FLIP ratio: share of its own velocity a particle keeps per second
    #[param(range = 0.0..=1.0, default = 0.9)]
    pub flip_ratio: f64,
    /// seconds a foam fleck lives
    #[param(range = 0.1..=60.0, default = 3.0)]
    pub lifetime: f64,
    /// most particles alive at once
    #[param(range = 0..=2_000_000, default = 60_000)]
    pub max_particles: i64,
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

impl FluidsParams {
    fn rules(&self, v: &mut dyn Visitor) {
        v.rule("settle_min", self.settle_min <= self.settle_max, "at most settle_max");
    }
}

/// Which plume a [`PlumeChoice`] is: its defaults (a table gives only what it changes).
pub trait PlumeKind: Clone {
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Params)]
#[serde(deny_unknown_fields, default, bound = "K: PlumeKind")]
#[params(no_default)]
pub struct PlumeChoice<K: PlumeKind> {
    /// chance that a seed has it
    #[param(range = 0.0..=1.0)]
    pub chance: f64,
    /// from the camera along its view, m
    #[param(range = 0.0..=1000.0, unit = "m")]
    pub distance: f64,
    /// to the left of the view's line, m
    #[param(range = -1000.0..=1000.0, unit = "m")]
    pub offset: f64,
    /// radius of the burning or smoking ground, m
    #[param(range = 0.05..=50.0, unit = "m")]
    pub radius: f64,
    /// the box: half its height, its width, m
    #[param(range = 0.5..=200.0, unit = "m")]
    pub extent: f64,
    /// voxels along the box's height
    #[param(range = 8..=512)]
    pub voxels: i64,
    /// seconds it has burnt before the first frame
    #[param(range = 0.0..=600.0)]
    pub age: f64,
    /// max temp: blackbody temperature of the hottest gas, K
    #[param(range = 300.0..=4000.0, unit = "K")]
    pub max_temp: f64,
    /// gas heat: temperature a unit of burnt fuel gives
    #[param(range = 0.0..=10.0)]
    pub gas_heat: f64,
    /// buoyancy: upward acceleration per unit temperature, m/s^2
    #[param(range = 0.0..=100.0, unit = "m/s^2")]
    pub buoyancy: f64,
    /// burn rate: share of the fuel burnt per second
    #[param(range = 0.0..=100.0)]
    pub burn_rate: f64,
    /// flame vorticity: confinement in the flame
    #[param(range = 0.0..=10.0)]
    pub flame_vorticity: f64,
    /// smoke vorticity: confinement in the smoke
    #[param(range = 0.0..=10.0)]
    pub smoke_vorticity: f64,
    /// dissolve speed: share of smoke thinning per second
    #[param(range = 0.0..=10.0)]
    pub dissolve_speed: f64,
    /// noise scale: turbulence feature size, m
    #[param(range = 0.05..=100.0, unit = "m")]
    pub noise_scale: f64,
    /// noise strength: turbulence acceleration, m/s^2
    #[param(range = 0.0..=100.0, unit = "m/s^2")]
    pub noise_strength: f64,
    /// laminar wind the plume leans into, m/s
    #[param(range = 0.0..=40.0, unit = "m/s")]
    pub wind_speed: f64,
    /// wind direction, degrees from +x
    #[param(range = -360.0..=360.0, unit = "deg")]
    pub wind_direction_deg: f64,
    /// fuel emitted per second per voxel (0: smoke only)
    #[param(range = 0.0..=100.0)]
    pub fuel: f64,
    /// smoke emitted per second per voxel
    #[param(range = 0.0..=100.0)]
    pub smoke: f64,
    /// extinction at density 1, 1/m
    #[param(range = 0.0..=100.0)]
    pub extinction: f64,
    /// single-scattering albedo of the smoke
    #[param(range = 0.0..=1.0)]
    pub albedo: f64,
    /// surface emission: blackbody intensity of the hot gas
    #[param(range = 0.0..=100.0)]
    pub surface_emission: f64,
    #[serde(skip)]
    #[param(skip)]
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
