//! Rain, snow and dust as one `UsdGeom.Points` per kind (windy leaves as a PointInstancer of
//! leaf surfaces), sampled at each frame inside the camera's view volume out to where a
//! particle is smaller than a pixel.

use strata_core::Seed;
use strata_usd::tokens;
use strata_usd::{LayerWriter, PointsSample, StageCamera, UsdError};
use strata_weather::{Precipitation, PrecipitationKind, PrecipitationParams, ViewVolume, Wind};

use crate::leaves::{self, LayerFiles};
use strata_pipeline::Frames;

pub const PRECIPITATION_PATH: &str = "/World/Weather/Precipitation";

/// The camera's view volume out to `far`.
pub fn view_volume(camera: &StageCamera, far: f32) -> ViewVolume {
    let aspect = (camera.horizontal_aperture_mm / camera.vertical_aperture_mm) as f32;
    ViewVolume::from_world_from_camera(
        camera.to_world.as_mat4(),
        camera.vertical_fov().to_degrees() as f32,
        aspect,
        camera.near as f32,
        far,
    )
}

/// The particle view: the camera's, ending where a particle falls under one pixel (or at the
/// camera's far plane). What the image shows of a falling particle is its streak over a
/// half-frame shutter, so the longer of its size and that streak decides.
pub fn particle_view(
    camera: &StageCamera,
    params: &PrecipitationParams,
    wind: &Wind,
    height_px: u32,
    fps: f64,
) -> ViewVolume {
    let full = view_volume(camera, camera.far as f32);
    let streak = params.steady_velocity(wind).length() * (0.5 / fps) as f32;
    let seen = (params.size as f32).max(streak);
    let far = full.far_for_pixel(seen, height_px).min(camera.far as f32);
    full.with_far(far.max(camera.near as f32 * 2.0))
}

/// The view shortened until it holds no more than `max_particles` on average: a frame costs
/// what the particles in the view's box cost, so a dense dust far out would take billions.
/// The nearest particles, the ones a pixel resolves, are kept.
fn within_budget(precipitation: &Precipitation, view: ViewVolume, params: &PrecipitationParams) -> ViewVolume {
    let params = &params.clamped();
    let budget = params.max_particles as u32 as f64;
    let expected = precipitation.expected_count(&view);
    if expected <= budget {
        return view;
    }
    // The view's volume grows as the cube of its far distance.
    let far = (view.far * (budget / expected).cbrt() as f32).max(view.near * 2.0);
    view.with_far(far)
}

/// Authors the particles at each frame and returns the count per frame.
#[allow(clippy::too_many_arguments)]
pub fn author(
    w: &LayerWriter,
    files: &LayerFiles,
    params: &PrecipitationParams,
    wind: &Wind,
    seed: Seed,
    camera: &StageCamera,
    height_px: u32,
    frames: &Frames,
) -> Result<Vec<usize>, String> {
    let usd = |e: UsdError| e.to_string();
    let precipitation = Precipitation::new(params, wind, seed.child("precipitation"));
    let view = within_budget(&precipitation, particle_view(camera, params, wind, height_px, frames.fps), params);
    let made: Vec<_> = frames.codes.iter().map(|&f| precipitation.frame(frames.seconds(f), &view)).collect();
    let kind = params.kind.to_string();
    let path = format!("{PRECIPITATION_PATH}/{}", capitalised(&kind));
    w.define(PRECIPITATION_PATH, "Scope", None).map_err(usd)?;
    if params.kind == PrecipitationKind::Leaves {
        let rows: Vec<_> = frames.codes.iter().copied().zip(&made).collect();
        leaves::author(w, files, &path, &rows, seed.child("leaves"))?;
    } else {
        let ids: Vec<Vec<i64>> = made.iter().map(|m| m.ids.iter().map(|&id| id as i64).collect()).collect();
        let samples: Vec<PointsSample> = made
            .iter()
            .zip(&frames.codes)
            .zip(&ids)
            .map(|((m, &time), ids)| PointsSample {
                time,
                positions: &m.positions,
                widths: &m.widths,
                velocities: &m.velocities,
                ids,
            })
            .collect();
        w.points(&path, &samples).map_err(usd)?;
    }
    let kind_attr = (tokens::precipitation::KIND.to_owned(), strata_usd::Value::Token(kind.clone()));
    w.apply_api(&path, tokens::precipitation::API, &[kind_attr], &[]).map_err(usd)?;
    w.semantic_label(&path, &kind).map_err(usd)?;
    Ok(made.iter().map(|m| m.positions.len()).collect())
}

fn capitalised(name: &str) -> String {
    let mut chars = name.chars();
    chars.next().map_or(String::new(), |c| c.to_uppercase().chain(chars).collect())
}
