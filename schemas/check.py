"""Check that USD registers Strata's codeless API schemas and accepts stages that use them.

    PXR_PLUGINPATH_NAME=/path/to/schemas .venv/bin/python schemas/check.py
    .venv-blender/bin/python schemas/check.py --blender    (imports bpy, then Blender's own pxr)

Exits 0 when every check passes, 1 (listing the failures) otherwise. If PXR_PLUGINPATH_NAME does
not name this folder the script adds it before importing pxr, as the Rust side and the render
process do. The checks run in a child process so that USD's warnings and errors, which go
straight to stderr, can be caught too: any diagnostic output is a failure.
"""

import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
CHILD_FLAG = "--child"

# name -> (type name, variability, fallback) for every property; None type name = relationship.
U, V = "uniform", "varying"
EXPECTED = {
    "StrataGeneratorAPI": {
        "strata:generator:name": ("token", U, None),
        "strata:generator:version": ("int", U, None),
        "strata:generator:seed": ("uint64", U, None),
        "strata:generator:preset": ("string", U, None),
    },
    "StrataMaterialAPI": {
        "strata:material:family": ("token", U, None),
        "strata:material:seed": ("uint64", U, None),
        "strata:material:graph": ("string", U, None),
        "strata:material:tileSize": ("float", U, None),
        "strata:material:displacement": ("token", U, "bump"),
        "strata:material:weightPrimvar": ("token", U, None),
        "strata:material:reliefPrimvar": ("token", U, None),
        "strata:material:restPrimvar": ("token", U, None),
    },
    "StrataSkyAPI": {
        "strata:sky:model": ("token", U, "multipleScattering"),
        "strata:sky:sunElevation": ("float", V, 45.0),
        "strata:sky:sunAzimuth": ("float", V, 0.0),
        "strata:sky:sunAngularDiameter": ("float", V, 0.545),
        "strata:sky:sunIntensity": ("float", V, 1.0),
        "strata:sky:sunDisc": ("bool", V, True),
        "strata:sky:altitude": ("float", V, 0.0),
        "strata:sky:airDensity": ("float", V, 1.0),
        "strata:sky:dustDensity": ("float", V, 1.0),
        "strata:sky:ozoneDensity": ("float", V, 1.0),
        "strata:sky:sun": (None, U, None),
    },
    "StrataFogAPI": {
        "strata:fog:density": ("float", V, 0.0),
        "strata:fog:falloffHeight": ("float", V, 200.0),
        "strata:fog:baseAltitude": ("float", V, 0.0),
        "strata:fog:albedo": ("color3f", V, (1.0, 1.0, 1.0)),
        "strata:fog:anisotropy": ("float", V, 0.0),
    },
    "StrataWaterMediumAPI": {
        "strata:water:absorption": ("color3f", V, (0.0, 0.0, 0.0)),
        "strata:water:scattering": ("color3f", V, (0.0, 0.0, 0.0)),
        "strata:water:anisotropy": ("float", V, 0.0),
        "strata:water:caustics": ("float", V, 0.0),
        "strata:water:causticScale": ("float", V, 1.0),
    },
    "StrataVolumeAPI": {
        "strata:volume:density": ("float", V, 1.0),
        "strata:volume:albedo": ("color3f", V, (1.0, 1.0, 1.0)),
        "strata:volume:anisotropy": ("float", V, 0.0),
        "strata:volume:blackbody": ("float", V, 0.0),
        "strata:volume:maxTemperature": ("float", V, 1500.0),
        "strata:volume:kind": ("token", U, None),
        "strata:volume:voxelSize": ("float", U, None),
    },
    "StrataPrecipitationAPI": {
        "strata:precipitation:kind": ("token", U, "rain"),
    },
    "StrataWeatherAPI": {
        "strata:weather:windSpeed": ("double", V, 0.0),
        "strata:weather:windDirection": ("double", V, 0.0),
        "strata:weather:windVelocity": ("vector3f", V, (0.0, 0.0, 0.0)),
        "strata:weather:wetness": ("float", V, 0.0),
        "strata:weather:snowCover": ("float", V, 0.0),
    },
}
SKY_MODELS = ["multipleScattering", "singleScattering"]


def _plugin_env():
    env = dict(os.environ)
    paths = [p for p in env.get("PXR_PLUGINPATH_NAME", "").split(os.pathsep) if p]
    if not any(os.path.realpath(p) == os.path.realpath(HERE) for p in paths):
        paths.insert(0, HERE)
    env["PXR_PLUGINPATH_NAME"] = os.pathsep.join(paths)
    return env


def _close(a, b):
    if isinstance(b, float) and isinstance(a, float):
        return abs(a - b) <= 1e-6 * max(1.0, abs(b))
    return a == b


def run_checks(blender):
    failures = []

    def check(ok, what):
        if not ok:
            failures.append(what)
        return ok

    try:
        _checks(blender, check)
    except Exception as e:  # a Tf error raised as an exception, or a missing API
        check(False, "%s: %s" % (type(e).__name__, " ".join(str(e).split())))
    for f in failures:
        print("FAIL: " + f)
    print("schemas/check.py: %s (%d checks failed)" % ("FAILED" if failures else "ok", len(failures)))
    return 1 if failures else 0


def _lint(stage, check):
    """What UsdValidation (25.x) does not look at: every applied API schema is registered, and
    every authored attribute a schema defines has the schema's type."""
    from pxr import Usd
    reg = Usd.SchemaRegistry()
    for prim in stage.Traverse():
        for name in prim.GetPrimTypeInfo().GetAppliedAPISchemas():
            check(reg.FindAppliedAPIPrimDefinition(name) is not None,
                  "%s: applied API schema %s is not registered" % (prim.GetPath(), name))
        definition = prim.GetPrimDefinition()
        for attr in prim.GetAuthoredAttributes():
            want = definition.GetSchemaAttributeSpec(attr.GetName())
            if want is None:
                continue
            for spec in attr.GetPropertyStack(Usd.TimeCode.Default()):
                check(spec.typeName == want.typeName,
                      "%s: authored as %s, the schema says %s"
                      % (attr.GetPath(), spec.typeName, want.typeName))


def _check_blender_import(path, check):
    """Import the exported stage with Blender's USD importer and look at it from a USDHook,
    the way the render side reads the schemas (Blender drops API-schema attributes on import).
    Blender's bundled pxr must be on sys.path before get_stage() is called: without it bpy 5.0
    as a module aborts the whole process (pxr_boost::python::error_already_set)."""
    import bpy
    seen = {}

    class StrataCheckHook(bpy.types.USDHook):
        bl_idname = "strata_schema_check"
        bl_label = "Strata schema check"

        @staticmethod
        def on_import(context):
            stage = context.get_stage()
            for prim_path, name in (("/World/Scatter/rocks", "StrataGeneratorAPI"),
                                    ("/World/Looks/Ground", "StrataMaterialAPI"),
                                    ("/World/Lights/Sky", "StrataSkyAPI")):
                seen[name] = stage.GetPrimAtPath(prim_path).HasAPI(name)
            sky = stage.GetPrimAtPath("/World/Lights/Sky")
            seen["sunElevation"] = sky.GetAttribute("strata:sky:sunElevation").Get()
            seen["sunAzimuth"] = sky.GetAttribute("strata:sky:sunAzimuth").Get()

    bpy.utils.register_class(StrataCheckHook)
    try:
        result = bpy.ops.wm.usd_import(filepath=path)
    finally:
        bpy.utils.unregister_class(StrataCheckHook)
    check(result == {"FINISHED"}, "Blender's USD import returned %s" % result)
    print("Blender USDHook saw: %s" % seen)
    for name in ("StrataGeneratorAPI", "StrataMaterialAPI", "StrataSkyAPI"):
        check(seen.get(name) is True, "Blender USDHook: HasAPI(%s) is %r" % (name, seen.get(name)))
    check(seen.get("sunElevation") == 12.5 and seen.get("sunAzimuth") == 0,
          "Blender USDHook: sky attributes %r" % seen)


def _checks(blender, check):
    if blender:
        import bpy  # noqa: F401  (Blender first, so its bundled USD libraries are the ones used)
        bundled = os.path.join(bpy.utils.resource_path("LOCAL"), "python", "lib",
                               "python%d.%d" % sys.version_info[:2], "site-packages")
        try:
            import pxr  # noqa: F401
        except ImportError:
            # bpy as a module keeps its pxr off sys.path.
            print("pxr is not importable after `import bpy`; using Blender's bundled %s"
                  % os.path.relpath(bundled, os.path.dirname(os.path.dirname(bpy.utils.resource_path("LOCAL")))))
            sys.path.append(bundled)
    from pxr import Sdf, Tf, Usd, UsdGeom, UsdLux, UsdShade

    print("USD %s from %s" % (".".join(map(str, Usd.GetVersion())),
                              os.path.dirname(Usd.__file__)))
    reg = Usd.SchemaRegistry()
    for name, props in EXPECTED.items():
        pd = reg.FindAppliedAPIPrimDefinition(name)
        if not check(pd is not None, "%s: no applied API prim definition" % name):
            continue
        check(sorted(pd.GetPropertyNames()) == sorted(props),
              "%s: properties %s, expected %s" % (name, sorted(pd.GetPropertyNames()),
                                                  sorted(props)))
        check(bool(pd.GetDocumentation()), "%s: no documentation" % name)
        for prop, (type_name, variability, fallback) in props.items():
            where = "%s.%s" % (name, prop)
            check(bool(pd.GetPropertyDocumentation(prop)), "%s: no documentation" % where)
            if type_name is None:
                spec = pd.GetSchemaRelationshipSpec(prop)
                check(spec is not None, "%s: not a relationship" % where)
                continue
            spec = pd.GetSchemaAttributeSpec(prop)
            if not check(spec is not None, "%s: not an attribute" % where):
                continue
            check(str(spec.typeName) == type_name,
                  "%s: type %s, expected %s" % (where, spec.typeName, type_name))
            want_var = Sdf.VariabilityUniform if variability == U else Sdf.VariabilityVarying
            check(spec.variability == want_var,
                  "%s: variability %s, expected %s" % (where, spec.variability, variability))
            got = spec.default if spec.HasDefaultValue() else None
            check(_close(got, fallback), "%s: fallback %r, expected %r" % (where, got, fallback))
        tf_type = Usd.SchemaRegistry.GetTypeFromSchemaTypeName(name)
        if check(tf_type != Tf.Type.Unknown, "%s: no TfType" % name):
            check(Usd.SchemaRegistry.GetSchemaTypeName(tf_type) == name,
                  "%s: GetSchemaTypeName gives %r" % (name, Usd.SchemaRegistry.GetSchemaTypeName(tf_type)))
            check(Usd.SchemaRegistry.IsAppliedAPISchema(tf_type),
                  "%s: IsAppliedAPISchema is false" % name)
            check(not Usd.SchemaRegistry.IsMultipleApplyAPISchema(tf_type),
                  "%s: IsMultipleApplyAPISchema is true" % name)
            check(not Usd.SchemaRegistry.IsConcrete(tf_type), "%s: IsConcrete is true" % name)
            check(Usd.SchemaRegistry.GetSchemaKind(name) == Usd.SchemaKind.SingleApplyAPI,
                  "%s: schema kind %s" % (name, Usd.SchemaRegistry.GetSchemaKind(name)))
    sky_model = reg.FindAppliedAPIPrimDefinition("StrataSkyAPI")
    if sky_model is not None:
        spec = sky_model.GetSchemaAttributeSpec("strata:sky:model")
        check(spec is not None and list(spec.allowedTokens) == SKY_MODELS,
              "StrataSkyAPI.strata:sky:model: allowedTokens %s" % (spec and list(spec.allowedTokens)))

    # A small stage in the project's conventions that uses all three schemas.
    stage = Usd.Stage.CreateInMemory("check.usda")
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    world = UsdGeom.Xform.Define(stage, "/World").GetPrim()
    stage.SetDefaultPrim(world)
    group = UsdGeom.Xform.Define(stage, "/World/Scatter/rocks").GetPrim()
    material = UsdShade.Material.Define(stage, "/World/Looks/Ground").GetPrim()
    dome = UsdLux.DomeLight.Define(stage, "/World/Lights/Sky")
    sun = UsdLux.DistantLight.Define(stage, "/World/Lights/Sun")
    dome.CreateIntensityAttr(1.0)
    sun.CreateIntensityAttr(1.0)
    sky = dome.GetPrim()
    for prim, name in ((group, "StrataGeneratorAPI"), (material, "StrataMaterialAPI"),
                       (sky, "StrataSkyAPI")):
        check(prim.CanApplyAPI(name), "%s: CanApplyAPI is false on %s" % (name, prim.GetPath()))
        check(prim.ApplyAPI(name), "%s: ApplyAPI failed on %s" % (name, prim.GetPath()))
        check(prim.HasAPI(name), "%s: HasAPI is false after ApplyAPI" % name)
        check(name in prim.GetAppliedSchemas(), "%s: not in GetAppliedSchemas()" % name)
        for prop, (type_name, _, fallback) in EXPECTED[name].items():
            if type_name is None:
                rel = prim.GetRelationship(prop)
                check(rel.IsValid() and rel.IsDefined() and not rel.IsAuthored(),
                      "%s: relationship %s not defined by the schema" % (name, prop))
                continue
            attr = prim.GetAttribute(prop)
            if not check(attr.IsValid() and attr.IsDefined(),
                         "%s: attribute %s not defined on the prim" % (name, prop)):
                continue
            check(not attr.IsAuthored(), "%s: %s is authored" % (name, prop))
            check(str(attr.GetTypeName()) == type_name,
                  "%s: %s has type %s" % (name, prop, attr.GetTypeName()))
            check(_close(attr.Get(), fallback),
                  "%s: %s.Get() gives %r, expected the fallback %r" % (name, prop, attr.Get(), fallback))
    check(sky.GetAttribute("strata:sky:sunElevation").Get() == 45,
          "StrataSkyAPI: sunElevation fallback is not 45")

    # Author values the way the generators will.
    group.GetAttribute("strata:generator:name").Set("rocks")
    group.GetAttribute("strata:generator:version").Set(1)
    group.GetAttribute("strata:generator:seed").Set(2**64 - 1)
    group.CreateAttribute("strata:generator:params:density", Sdf.ValueTypeNames.Float,
                          custom=True, variability=Sdf.VariabilityUniform).Set(0.25)
    material.GetAttribute("strata:material:family").Set("terrainGround")
    material.GetAttribute("strata:material:seed").Set(7)
    material.CreateAttribute("strata:material:params:baseColor", Sdf.ValueTypeNames.Color3f,
                             custom=True, variability=Sdf.VariabilityUniform).Set((0.4, 0.3, 0.2))
    sky.GetAttribute("strata:sky:model").Set("singleScattering")
    sky.GetAttribute("strata:sky:sunElevation").Set(12.5)
    sky.GetRelationship("strata:sky:sun").SetTargets([sun.GetPath()])

    # Export, read back, and check that the schemas survive the round trip.
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "check.usda")
        check(stage.GetRootLayer().Export(path), "exporting the stage failed")
        back = Usd.Stage.Open(path)
        check(back is not None, "re-opening the exported stage failed")
        if back is not None:
            bsky = back.GetPrimAtPath("/World/Lights/Sky")
            check(bsky.HasAPI("StrataSkyAPI"), "StrataSkyAPI lost in the round trip")
            check(back.GetPrimAtPath("/World/Looks/Ground").HasAPI("StrataMaterialAPI"),
                  "StrataMaterialAPI lost in the round trip")
            bgroup = back.GetPrimAtPath("/World/Scatter/rocks")
            check(bgroup.HasAPI("StrataGeneratorAPI"), "StrataGeneratorAPI lost in the round trip")
            check(bgroup.GetAttribute("strata:generator:seed").Get() == 2**64 - 1,
                  "uint64 seed did not round-trip")
            check(bsky.GetAttribute("strata:sky:model").Get() == "singleScattering",
                  "sky model did not round-trip")
            check(bsky.GetAttribute("strata:sky:sunAzimuth").Get() == 0,
                  "sunAzimuth fallback lost in the round trip")
            check(list(bsky.GetRelationship("strata:sky:sun").GetTargets())
                  == [Sdf.Path("/World/Lights/Sun")], "sky sun target did not round-trip")
            try:
                from pxr import UsdValidation
            except ImportError:
                UsdValidation = None
                check(False, "pxr.UsdValidation is not available")
            if UsdValidation is not None:
                validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
                ctx = UsdValidation.ValidationContext(validators)
                errors = ctx.Validate(back)
                print("UsdValidation: %d validators, %d findings" % (len(validators), len(errors)))
                for err in errors:
                    text = "%s: %s %s" % (err.GetName(), err.GetMessage(),
                                          [str(s.GetPrim().GetPath()) if s.GetPrim() else ""
                                           for s in err.GetSites()])
                    print("  " + text)
                    check(False, "UsdValidation: " + text)
            _lint(back, check)
        if blender:
            _check_blender_import(path, check)


def main(argv):
    blender = "--blender" in argv
    if CHILD_FLAG in argv:
        return run_checks(blender)
    args = [sys.executable, os.path.abspath(__file__), CHILD_FLAG] + (["--blender"] if blender else [])
    proc = subprocess.run(args, env=_plugin_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True)
    sys.stdout.write(proc.stdout)
    # Blender prints a few lines of its own on start-up; only USD's diagnostics count.
    stderr = [l for l in proc.stderr.splitlines() if l.strip()]
    if blender:
        stderr = [l for l in stderr if not l.startswith(("Color management:", "Read prefs:",
                                                         "Read blend:"))]
    if stderr:
        sys.stdout.write("diagnostics on stderr:\n" + "\n".join("  " + l for l in stderr) + "\n")
    if proc.returncode != 0:
        return 1
    if stderr:
        print("schemas/check.py: FAILED (diagnostics on stderr)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
