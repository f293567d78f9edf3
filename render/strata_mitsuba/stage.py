"""The composed stage: render settings, the camera, the frame, and the walk over prims."""

import math
import os

import numpy as np
from pxr import Gf, Usd, UsdGeom, UsdRender


class StageError(Exception):
    """A stage the translator cannot render, in one line naming the prim or file."""


def open_stage(path):
    if not os.path.isfile(path):
        raise StageError("%s: no such stage" % path)
    stage = Usd.Stage.Open(path)
    if stage is None:
        raise StageError("%s: usd-core cannot open it" % path)
    return stage


def frame_time(stage, frame):
    """The time code rendered: --frame, else the stage's start, else Default."""
    if frame is not None:
        return Usd.TimeCode(frame)
    if stage.HasAuthoredTimeCodeRange():
        return Usd.TimeCode(stage.GetStartTimeCode())
    return Usd.TimeCode.Default()


def render_settings(stage):
    """The root layer's renderSettingsPrimPath, else the first RenderSettings prim, or None."""
    path = stage.GetMetadata("renderSettingsPrimPath") or \
        stage.GetRootLayer().customLayerData.get("renderSettingsPrimPath")
    if path:
        prim = stage.GetPrimAtPath(path)
        if prim and prim.IsA(UsdRender.Settings):
            return UsdRender.Settings(prim)
    for prim in stage.Traverse():
        if prim.IsA(UsdRender.Settings):
            return UsdRender.Settings(prim)
    return None


def camera_prim(stage, settings):
    """The settings' camera, else the first Camera on the stage."""
    if settings is not None:
        targets = settings.GetCameraRel().GetForwardedTargets()
        if targets:
            prim = stage.GetPrimAtPath(targets[0])
            if not prim or not prim.IsA(UsdGeom.Camera):
                raise StageError("%s.camera: %s is not a Camera" % (settings.GetPath(), targets[0]))
            return prim
    for prim in stage.Traverse():
        if prim.IsA(UsdGeom.Camera):
            return prim
    raise StageError("the stage has no Camera")


def resolution(settings, wanted):
    if wanted is not None:
        return wanted
    if settings is not None:
        res = settings.GetResolutionAttr().Get()
        if res is not None:
            return int(res[0]), int(res[1])
    return 1920, 1080


def to_mitsuba(matrix):
    """A USD (row-vector) 4x4 matrix as Mitsuba's column-vector transform."""
    import mitsuba as mi
    return mi.ScalarTransform4f(np.array(matrix, dtype=np.float64).T.tolist())


# USD cameras look down -Z with +X to the right; Mitsuba's look down +Z with +X to the left:
# a half turn about Y between them.
_CAMERA_FLIP = Gf.Matrix4d(-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1)


def camera(stage, prim, t, size, gaps):
    """Mitsuba's sensor for a UsdGeom.Camera: perspective, or thinlens where fStop > 0;
    the field of view from the horizontal aperture and focal length (both in tenths of a
    scene unit, so their ratio is unit-free), clipping from clippingRange."""
    cam = UsdGeom.Camera(prim).GetCamera(t)
    world = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(t)
    if cam.projection != Gf.Camera.Perspective:
        gaps.add("orthographic camera (rendered as perspective)", str(prim.GetPath()))
    if cam.horizontalApertureOffset or cam.verticalApertureOffset:
        gaps.add("camera aperture offset", str(prim.GetPath()))
    w, h = size
    # Fit the horizontal aperture (as Blender's importer and Strata's ground truth do).
    fov = math.degrees(2.0 * math.atan(0.5 * cam.horizontalAperture / cam.focalLength))
    near, far = cam.clippingRange.min, cam.clippingRange.max
    sensor = {"type": "perspective", "fov": fov, "fov_axis": "x", "near_clip": near,
              "far_clip": far, "to_world": to_mitsuba(_CAMERA_FLIP * world)}
    units = UsdGeom.GetStageMetersPerUnit(stage)
    info = {"prim": str(prim.GetPath()), "fov_x_deg": fov, "clip": [near, far],
            "focal_length_mm": cam.focalLength * 100.0 * units,
            "horizontal_aperture_mm": cam.horizontalAperture * 100.0 * units}
    if cam.fStop > 0 and cam.focusDistance > 0:
        # Aperture radius = focal length / (2 N); the focal length is in tenths of a unit.
        radius = 0.1 * cam.focalLength / (2.0 * cam.fStop)
        sensor.update(type="thinlens", aperture_radius=radius, focus_distance=cam.focusDistance)
        info.update(f_stop=cam.fStop, focus_distance=cam.focusDistance, aperture_radius=radius)
    sensor["film"] = {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"},
                      "pixel_format": "rgb", "sample_border": False}
    eye = world.ExtractTranslation()
    forward = -Gf.Vec3d(world.GetRow3(2)).GetNormalized()
    right = Gf.Vec3d(world.GetRow3(0)).GetNormalized()
    up = Gf.Vec3d(world.GetRow3(1)).GetNormalized()
    info["frame"] = {"eye": list(eye), "forward": list(forward), "right": list(right),
                     "up": list(up)}
    return sensor, info


def z_factor(info, size):
    """Per pixel, cos of the angle between its centre's ray and the view axis: Mitsuba's
    depth AOV is the distance along the ray, Strata's depth the distance along the axis."""
    w, h = size
    tan_x = math.tan(math.radians(info["fov_x_deg"]) / 2.0)
    tan_y = tan_x * h / w
    x = ((np.arange(w) + 0.5) / w * 2.0 - 1.0) * tan_x
    y = ((np.arange(h) + 0.5) / h * 2.0 - 1.0) * tan_y
    xx, yy = np.meshgrid(x, y)
    return 1.0 / np.sqrt(1.0 + xx * xx + yy * yy)


def renderable(prim, t):
    """Visible at t, with a purpose that renders (default or render; not proxy or guide)."""
    img = UsdGeom.Imageable(prim)
    if not img:
        return True
    if img.ComputeVisibility(t) == UsdGeom.Tokens.invisible:
        return False
    return img.ComputePurpose() in (UsdGeom.Tokens.default_, UsdGeom.Tokens.render)


def instances_geometry(stage):
    """Whether the stage has native instances or a PointInstancer with instances."""
    for prim in stage.Traverse():
        if prim.IsInstance():
            return True
        if prim.IsA(UsdGeom.PointInstancer):
            indices = UsdGeom.PointInstancer(prim).GetProtoIndicesAttr().Get(Usd.TimeCode.EarliestTime())
            if indices is not None and len(indices):
                return True
    return False
