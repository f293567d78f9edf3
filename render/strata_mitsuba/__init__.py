"""Strata's second renderer: the composed USD stage translated into a Mitsuba 3 scene.

Run by `.venv-mitsuba` (mitsuba, drjit, usd-core) in its own process, as `python -m
strata_mitsuba` with `render/` on the path (crates/render/src/mitsuba.rs does that). It reads
the stage the way a USD importer would, through usd-core's composed view: it knows the
standard schemas (UsdGeom, UsdShade's UsdPreviewSurface, UsdLux, UsdSkel, UsdVol, UsdRender)
and, of Strata's own, only StrataSkyAPI (the physical sky a DomeLight carries) and
StrataExposureAPI (how bright the frame is). Whatever it cannot translate it names in
`render.json` ("untranslated") and on one line of stderr.

Modules, one job each: `stage` (settings, camera, the walk over prims), `geometry` (meshes to
triangle arrays: primvars, GeomSubsets, skinning), `subdiv` (Catmull-Clark), `materials`
(UsdPreviewSurface to BSDFs and textures), `lights` (UsdLux), `sky` (the physical sky baked
by Blender's own sky model into an environment map), `volumes` (UsdVol through the VDB
reader), `exposure` (StrataExposureAPI, the preview's tone curve), `output` (files written
under temporary names), `gaps` (what was left out), `variant` (which Mitsuba variant runs).
"""
