"""Import a Strata stage into Blender 5.0.1 and fix what its USD importer gets wrong.

Importing this module (through strata_common) sets PXR_PLUGINPATH_NAME, imports bpy and puts
Blender's bundled pxr on sys.path. Never import usd-core's pxr here.

Each importer trap has its own small function (fix_*), applied by `import_stage`; the numbers
each one compensates were measured on bpy 5.0.1 (see render/README.md). They live along their
seams: strata_hook (what the import hook reads), strata_traps (cameras, resolution, frames,
lights), strata_sky (sky and grey card), strata_semantics (labels and instance ids),
strata_weather (clouds, fog, precipitation), beside strata_skel, strata_materials, strata_water
and strata_surface_weather. The names the renderer, the other modules and the tests use are
re-exported here, so `strata_pipeline` stays their one entry point.
"""

import os
import time

# First: strata_common sets PXR_PLUGINPATH_NAME before anything imports bpy.
from strata_common import StrataError, _node_material, _objects_of  # noqa: F401

import bpy  # noqa: E402
import strata_skel  # noqa: E402
import strata_surface_weather  # noqa: E402
import strata_water  # noqa: E402
# Re-exported (noqa: F401): the renderer, the other modules and the tests name them here.
from strata_hook import _CAPTURE, _register_hook, read_stage  # noqa: E402,F401
from strata_semantics import (  # noqa: E402,F401
    INSTANCE_ID_ATTRS, _collection_info_nodes, fix_instancer_prototypes, fix_semantics, join_id,
    prim_instance_id, split_id)
from strata_sky import (  # noqa: E402,F401
    _sky_node, fix_exposure, fix_sky, sky_disc_irradiance, sky_rotation_from_azimuth)
from strata_traps import (  # noqa: E402,F401
    IMPORTER_LOCAL_WATTS_PER_INTENSITY, IMPORTER_SUN_ANGLE_PER_ANGLE,
    IMPORTER_SUN_STRENGTH_PER_INTENSITY, fix_camera_units, fix_fps_and_frames, fix_lights,
    fix_resolution, fix_scene_camera, fix_world_before_import, light_energy, render_cameras)
from strata_weather import (  # noqa: E402,F401
    CLOUD_VOLUME_BOUNCES, FOG_NEGLIGIBLE_TRANSMITTANCE, VELOCITY_ATTR, _box, fix_clouds, fix_fog,
    fix_precipitation, fog_domain_half_size)


def import_stage(path, resolution=None, fixes=None, progress=None, preview_surface=False,
                 fallback=()):
    """Factory-empty scene, import `path`, apply the fixes. `fixes` = names of fix_* functions
    to skip ({"-fix_lights"}) for tests that show each trap. Returns ctx (info, prim_map, ...).
    """
    skip = {f[1:] for f in (fixes or ()) if f.startswith("-")}
    if not os.path.isfile(path):
        raise StrataError("scene file not found: %s" % path)
    t0 = time.time()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    if "fix_world_before_import" not in skip:
        fix_world_before_import(scene)
    _CAPTURE.clear()
    hook = _register_hook()
    try:
        result = bpy.ops.wm.usd_import(filepath=os.path.abspath(path))
    except RuntimeError as e:
        raise StrataError("Blender's USD import of %s failed: %s" % (path, str(e).strip()))
    finally:
        bpy.utils.unregister_class(hook)
    if result != {"FINISHED"}:
        raise StrataError("Blender's USD import of %s returned %s" % (path, sorted(result)))
    if "error" in _CAPTURE:
        raise StrataError("reading %s in the import hook: %s" % (path, _CAPTURE["error"]))
    if "info" not in _CAPTURE:
        raise StrataError("the import hook did not run for %s" % path)
    users = {}
    for obj in bpy.data.objects:
        if obj.data is not None:
            users.setdefault(obj.data.as_pointer(), []).append(obj)
    ctx = {"info": _CAPTURE["info"], "prim_map": _CAPTURE["prim_map"], "scene": scene,
           "users": users, "preview_surface": preview_surface, "fallback": set(fallback)}
    if progress:
        progress(0.1, "imported")
    steps = [("fix_scene_camera", fix_scene_camera), ("fix_camera_units", fix_camera_units),
             ("fix_resolution", lambda s, c: fix_resolution(s, c, resolution)),
             ("fix_fps_and_frames", fix_fps_and_frames), ("fix_lights", fix_lights),
             ("fix_sky", fix_sky), ("fix_exposure", fix_exposure),
             ("fix_instancer_prototypes", fix_instancer_prototypes),
             ("fix_semantics", fix_semantics),
             ("fix_skeletons", strata_skel.fix_skeletons),
             ("fix_materials", _fix_materials),
             ("fix_curves", strata_skel.fix_curves),
             ("fix_clouds", fix_clouds), ("fix_fog", fix_fog),
             ("fix_precipitation", fix_precipitation),
             ("fix_water", strata_water.fix_water),
             ("fix_surface_weather", strata_surface_weather.fix_surface_weather)]
    ctx["fixed"] = {}
    ctx["timings"] = {"import": time.time() - t0}
    t1 = time.time()
    for name, fn in steps:
        if name in skip:
            continue
        t = time.time()
        ctx["fixed"][name] = fn(scene, ctx)
        ctx["timings"][name] = time.time() - t
    ctx["timings"]["fixes"] = time.time() - t1
    return ctx


def _fix_materials(scene, ctx):
    import strata_materials
    return strata_materials.build_materials(ctx, ctx.get("preview_surface", False),
                                            ctx.get("fallback", set()))
