//! Prim paths more than one stage or tool names: a stage that writes one and a stage that
//! reads it share the spelling here, not by importing each other.

/// The main camera; the render settings point at it.
pub const CAMERA_PATH: &str = "/World/Cameras/Main";
/// The stereo partner: a child of the main camera, so it follows any animation of it.
pub const STEREO_PATH: &str = "/World/Cameras/Main/Right";
/// What a `follow` trajectory keeps in view: an Xform on the ground at every frame, which the
/// creatures stage puts a walker on.
pub const SUBJECT_PATH: &str = "/World/Cameras/Subject";
/// A rig's other views, `View_1` to `View_<n>`, beside the main camera.
pub const RIG_PATH: &str = "/World/Cameras/View";
/// The terrain's flat water: the terrain stage writes it, weather and fluids replace parts of it.
pub const WATER_PATH: &str = "/World/Terrain/Water";
