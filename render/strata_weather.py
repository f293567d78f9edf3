"""Weather: clouds (Volumes over VDB grids), height fog (a domain around the camera) and
precipitation (Points). Applied after the exposure is metered: the grey card meters the sun
and sky in open air, so weather changes the image, never the exposure."""

import math
import sys

import bpy
from strata_common import StrataError, _node_material, _objects_of

# Scattering orders a cloud gets. Cycles' default is 0 (single scattering), which leaves a
# cloud of albedo 0.95 dark grey; measured on an optical depth 24 cloud at 160x90, 8 samples:
# mean luminance 0.277 at 8 bounces, 0.356 at 32, 0.361 at 64, render time unchanged.
CLOUD_VOLUME_BOUNCES = 32
# The fog domain reaches where the fog's transmittance is this small (or the far clip).
FOG_NEGLIGIBLE_TRANSMITTANCE = 1e-4


def _principled_volume(name, albedo, anisotropy):
    """A material whose only shader is a Principled Volume of single-scattering albedo
    `albedo` and Henyey-Greenstein `anisotropy`. With Absorption Color black, Cycles'
    Principled Volume has scattering = density x Color and absorption = density x (1 - Color),
    so its Density is the extinction (1/m) and Color the albedo. Returns (material, builder,
    node)."""
    mat, b = _node_material(name)
    node = b.node("ShaderNodeVolumePrincipled")
    node.inputs["Color"].default_value = tuple(albedo) + (1.0,)
    node.inputs["Absorption Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    node.inputs["Anisotropy"].default_value = anisotropy
    out = b.node("ShaderNodeOutputMaterial")
    b.link(node.outputs["Volume"], out.inputs["Volume"])
    return mat, b, node


def _volume_grid(obj, path, spec):
    """The grid a cloud's density comes from (the fieldName of its field:density, else of its
    only field), checked to be in the loaded VDB. Trap: a filePath that resolves to no file
    imports with an empty filepath and no grids, and renders as nothing, without a word."""
    fields = spec["fields"]
    field = fields.get("density") or (next(iter(fields.values())) if len(fields) == 1 else None)
    if field is None:
        raise StrataError("Volume %s has no field:density (fields: %s)"
                          % (path, ", ".join(sorted(fields)) or "none"))
    if not obj.data.filepath:
        raise StrataError("Volume %s: its field's filePath @%s@ does not resolve to a file"
                          % (path, field["file"]))
    grids = obj.data.grids
    names = [g.name for g in grids] if grids.load() else []
    if field["grid"] not in names:
        raise StrataError("Volume %s: %s has no grid %r (grids: %s%s)"
                          % (path, obj.data.filepath, field["grid"], ", ".join(names) or "none",
                             "; " + grids.error_message if grids.error_message else ""))
    return field["grid"]


def fix_clouds(scene, ctx):
    """Volumes (clouds): the importer reads the VDB but gives no shader. Each gets a Principled
    Volume: Density Attribute = its density grid, Density = strata:volume:density (grid value x
    it = extinction, 1/m), Color = strata:volume:albedo, Anisotropy = strata:volume:anisotropy;
    with strata:volume:blackbody > 0 and a temperature field (fire), blackbody emission at
    strata:volume:maxTemperature times that grid.
    Cycles' volume (and total) bounces rise to CLOUD_VOLUME_BOUNCES when there is a cloud."""
    done = {}
    for path, spec in sorted(ctx["info"]["volumes"].items()):
        for obj in _objects_of(ctx, path, {"VOLUME"}):
            grid = _volume_grid(obj, path, spec)
            mat, _b, node = _principled_volume("strata_volume " + path, spec["albedo"],
                                               spec["anisotropy"])
            node.inputs["Density"].default_value = spec["density"]
            node.inputs["Density Attribute"].default_value = grid
            # Fire glows by blackbody: Cycles multiplies Temperature by the temperature grid.
            temperature = spec["fields"].get("temperature")
            if spec["blackbody"] > 0.0 and temperature is not None:
                node.inputs["Blackbody Intensity"].default_value = spec["blackbody"]
                node.inputs["Temperature Attribute"].default_value = temperature["grid"]
                node.inputs["Temperature"].default_value = spec["maxTemperature"]
            obj.data.materials.clear()
            obj.data.materials.append(mat)
            done[path] = obj
    if done:
        c = scene.cycles
        c.volume_bounces = max(c.volume_bounces, CLOUD_VOLUME_BOUNCES)
        c.max_bounces = max(c.max_bounces, CLOUD_VOLUME_BOUNCES)   # it caps every kind
    return done


def fog_extinction(fog, z):
    """Extinction (1/m) at altitude z: density up to the base, e-folding every falloffHeight
    above it (crates/weather's HeightFog)."""
    return fog["density"] * math.exp(-max(z - fog["baseAltitude"], 0.0) / fog["falloffHeight"])


def fog_domain_half_size(fog, camera_z, clip_end):
    """Half the edge of the fog cube around the camera. A level ray keeps the camera's
    extinction k, so past ln(1/T)/k it is opaque to T = FOG_NEGLIGIBLE_TRANSMITTANCE; a rising
    ray leaves the fog within ln(1/T) falloff heights (the extinction has fallen by T there).
    The larger of the two, at most the camera's far clip (nothing beyond is drawn)."""
    depth = -math.log(FOG_NEGLIGIBLE_TRANSMITTANCE)
    k = fog_extinction(fog, camera_z)
    level = depth / k if k > 0.0 else math.inf
    return min(max(level, depth * fog["falloffHeight"]), clip_end)


def _box(name, lo, hi):
    """A closed box mesh object from corner `lo` to `hi`, faces wound outward (Cycles enters
    and leaves a volume by the side of the face a ray crosses)."""
    verts = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return bpy.data.objects.new(name, mesh)


def _cube(name, centre, half):
    """A closed cube of half-size `half` around `centre`."""
    return _box(name, tuple(c - half for c in centre), tuple(c + half for c in centre))


def _fog_density(b, fog):
    """density x exp(min(base - z, 0) / falloff) of the shading point's world z, as nodes."""
    geometry = b.node("ShaderNodeNewGeometry")
    xyz = b.node("ShaderNodeSeparateXYZ")
    b.link(geometry.outputs["Position"], xyz.inputs["Vector"])
    above = b.math("SUBTRACT", fog["baseAltitude"], xyz.outputs["Z"])
    above = b.math("MINIMUM", above, 0.0)
    decay = b.math("EXPONENT", b.math("DIVIDE", above, fog["falloffHeight"]))
    return b.math("MULTIPLY", decay, fog["density"])


def fix_fog(scene, ctx):
    """strata:fog:* becomes a cube around the camera (fog_domain_half_size) whose Principled
    Volume has Density = density x exp(-max(z - baseAltitude, 0) / falloffHeight) from the
    shading position's world z, Color = albedo, Anisotropy = anisotropy. Cycles' world volume
    is homogeneous only, hence the domain. Fog of density 0 adds nothing. Returns
    {"object", "half_size"} or None."""
    fog = ctx["info"].get("fog")
    if fog is None or fog["density"] <= 0.0:
        return None
    if fog["falloffHeight"] <= 0.0:
        raise StrataError("fog %s: strata:fog:falloffHeight must be > 0 m, got %g"
                          % (fog["path"], fog["falloffHeight"]))
    cam = scene.camera
    centre = cam.matrix_world.translation
    half = fog_domain_half_size(fog, centre.z, cam.data.clip_end)
    obj = _cube("strata_fog", centre, half)
    mat, b, node = _principled_volume("strata_fog", fog["albedo"], fog["anisotropy"])
    node.inputs["Density Attribute"].default_value = ""   # the density is the node graph's
    b.link(_fog_density(b, fog), node.inputs["Density"])
    obj.data.materials.append(mat)
    obj["strata_prim_path"] = fog["path"]
    scene.collection.objects.link(obj)
    return {"object": obj, "half_size": half}


# Principled BSDF inputs per precipitation kind; "translucency" (not a Principled input) is the
# share of light a flake passes through diffusely (a Translucent BSDF mixed in).
PRECIPITATION_LOOKS = {
    # Drops: clear water, a smooth refracting sphere.
    "rain": {"Base Color": (1.0, 1.0, 1.0), "Roughness": 0.02, "IOR": 1.33,
             "Transmission Weight": 1.0},
    # Flakes: white, matte, some light through.
    "snow": {"Base Color": (0.95, 0.95, 0.97), "Roughness": 0.9, "translucency": 0.3},
    # Dust: pale tan, matte, mostly see-through.
    "dust": {"Base Color": (0.76, 0.68, 0.54), "Roughness": 1.0, "Alpha": 0.3},
}


def precipitation_material(kind):
    """The shared material of a precipitation kind (PRECIPITATION_LOOKS)."""
    name = "strata_precipitation_" + kind
    if name in bpy.data.materials:
        return bpy.data.materials[name]
    look = dict(PRECIPITATION_LOOKS[kind])
    translucency = look.pop("translucency", 0.0)
    mat, b = _node_material(name)
    bsdf = b.node("ShaderNodeBsdfPrincipled")
    for socket, value in look.items():
        b.feed(bsdf.inputs[socket], value)
    shader = bsdf.outputs["BSDF"]
    if translucency:
        thin = b.node("ShaderNodeBsdfTranslucent")
        b.feed(thin.inputs["Color"], look["Base Color"])
        mix = b.node("ShaderNodeMixShader", inputs={"Fac": translucency})
        b.link(shader, mix.inputs[1])
        b.link(thin.outputs["BSDF"], mix.inputs[2])
        shader = mix.outputs["Shader"]
    out = b.node("ShaderNodeOutputMaterial")
    b.link(shader, out.inputs["Surface"])
    return mat


# The shutter, in frames, the weather stage sized precipitation for: a particle's streak is its
# speed x PRECIPITATION_SHUTTER / fps long, centred on where the frame puts it.
PRECIPITATION_SHUTTER = 0.5
# The point-cloud attribute Cycles turns into motion steps (the importer's name for `velocities`).
VELOCITY_ATTR = "velocity"


def _blur_precipitation(scene, objects):
    """Motion blur for the precipitation point clouds only. Measured on bpy 5.0.1
    (render/tests/test_weather.py, PrecipitationBlurTest): with scene motion blur on and the
    object's own flag on, Cycles moves each point from P - v s / (2 fps) to P + v s / (2 fps)
    across the shutter (s frames, centred), v = its `velocity` attribute in scene units (m) per
    second, which the importer copies from `velocities` unchanged. A still (one time sample)
    blurs alike. A point cloud with `velocity` never gets the MeshSequenceCache's deformation
    motion (positions re-read at sub-frames: held past the first and last sample, and dropped
    by Cycles where the point count changes), even where velocity is 0. Every other object, the
    camera included, keeps its blur off: weather changes only the weather, and a weather scene
    still compares with its clear twin pixel for pixel."""
    r = scene.render
    r.use_motion_blur = True
    r.motion_blur_shutter = PRECIPITATION_SHUTTER
    r.motion_blur_position = "CENTER"
    blurred = {o.as_pointer() for o in objects}
    for obj in bpy.data.objects:
        on = obj.as_pointer() in blurred
        obj.cycles.use_motion_blur = on
        if on:
            obj.cycles.use_deform_motion = True


def fix_precipitation(scene, ctx):
    """Precipitation Points (strata:precipitation:kind rain | snow | dust) import as point
    clouds (radius = width / 2, `velocities` -> the `velocity` attribute in m/s; time-sampled
    points through a MeshSequenceCache modifier that re-reads the stage each frame, keeping the
    data's materials) without a shader and, Cycles' motion blur being off, as sharp dots: each
    gets its kind's material, and Cycles blurs them over a PRECIPITATION_SHUTTER-frame shutter
    from their velocities (_blur_precipitation). Points without velocities get a warning: their
    blur then comes from the time samples alone (none in a still)."""
    done, blurred = {}, []
    for path, kind in sorted(ctx["info"]["precipitation"].items()):
        if kind not in PRECIPITATION_LOOKS:
            raise StrataError("%s: strata:precipitation:kind %r is not one of %s"
                              % (path, kind, ", ".join(sorted(PRECIPITATION_LOOKS))))
        for obj in _objects_of(ctx, path, {"POINTCLOUD"}):
            obj.data.materials.clear()
            obj.data.materials.append(precipitation_material(kind))
            velocity = obj.data.attributes.get(VELOCITY_ATTR)
            if velocity is None or (velocity.data_type, velocity.domain) != ("FLOAT_VECTOR",
                                                                             "POINT"):
                print("render: warning: %s has no velocities: it blurs only between its time "
                      "samples" % path, file=sys.stderr)
            done[path] = obj
            blurred.append(obj)
    if blurred:
        _blur_precipitation(scene, blurred)
    return done
