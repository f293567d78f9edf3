"""Bake a stage's physical sky (StrataSkyAPI) into a lat-long environment map with Blender's
own sky model, for renderers that have no such sky (render/strata_mitsuba).

    .venv-blender/bin/python render/strata_sky_bake.py --sky SKY_JSON --out SKY_EXR
        [--lamp-irradiance E] [--width W]

SKY_JSON holds the StrataSkyAPI values as strata_pipeline.read_stage reads them (model,
sunElevation, sunAzimuth, sunAngularDiameter, sunIntensity, sunDisc, altitude, airDensity,
dustDensity, ozoneDensity, intensity). The map is what Cycles' world shows after
strata_pipeline.fix_sky: the same sky node, the same strength (intensity x the scale that
makes its sun disc as bright as the sun lamp, --lamp-irradiance W/m2); with a lamp the disc
is left out, since the lamp is the sun. Rows run from the zenith down, column c looks at
azimuth 270 - 360 (c + 0.5) / W degrees (Blender's equirectangular camera turned 90 degrees
about X; measured). Prints one JSON line: {"scale", "disc_irradiance", "seconds"}.
"""

import argparse
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def main(argv):
    p = argparse.ArgumentParser(prog="strata_sky_bake.py")
    p.add_argument("--sky", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--lamp-irradiance", type=float, default=None)
    p.add_argument("--width", type=int, default=1024)
    p.add_argument("--samples", type=int, default=4)
    a = p.parse_args(argv)
    started = time.time()
    import strata_pipeline as sp   # imports bpy
    import bpy
    with open(a.sky) as f:
        sky = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    scale, e_disc = 1.0, None
    lamp = a.lamp_irradiance is not None and a.lamp_irradiance > 0
    if lamp and sky["sunElevation"] > -0.5 * sky["sunAngularDiameter"]:
        e_disc = sp.sky_disc_irradiance(sky)
        if e_disc > 1e-9:
            scale = a.lamp_irradiance / e_disc
    world = bpy.data.worlds.new("strata_sky_bake")
    sc.world = world
    world.use_nodes = True
    nt = world.node_tree
    nt.nodes.clear()
    node = sp._sky_node(nt, sky, disc=bool(sky["sunDisc"]) and not lamp)
    bg = nt.nodes.new("ShaderNodeBackground")
    out = nt.nodes.new("ShaderNodeOutputWorld")
    bg.inputs["Strength"].default_value = sky["intensity"] * scale
    nt.links.new(node.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
    cam_data = bpy.data.cameras.new("strata_sky_bake")
    cam_data.type = "PANO"
    cam_data.panorama_type = "EQUIRECTANGULAR"
    cam = bpy.data.objects.new("strata_sky_bake", cam_data)
    cam.rotation_euler = (math.radians(90.0), 0.0, 0.0)
    sc.collection.objects.link(cam)
    sc.camera = cam
    sc.render.engine = "CYCLES"
    sc.cycles.device = "CPU"
    sc.cycles.samples = a.samples
    sc.cycles.seed = 0
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.use_denoising = False
    sc.render.resolution_x, sc.render.resolution_y = a.width, a.width // 2
    sc.render.resolution_percentage = 100
    sc.view_settings.view_transform = "Standard"
    s = sc.render.image_settings
    s.media_type = "IMAGE"
    s.file_format = "OPEN_EXR"
    s.color_depth = "32"
    s.exr_codec = "ZIP"
    bpy.ops.render.render()
    bpy.data.images["Render Result"].save_render(a.out, scene=sc)
    print(json.dumps({"scale": scale, "disc_irradiance": e_disc,
                      "seconds": round(time.time() - started, 3)}), flush=True)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except SystemExit:
        raise
    except Exception as e:  # noqa: BLE001
        print("sky bake: error: %s: %s" % (type(e).__name__, e), file=sys.stderr, flush=True)
        sys.exit(1)
