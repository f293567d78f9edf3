"""What every module of the Blender side shares: the environment bpy needs, Strata's error, and
small helpers over the stage's attributes, the imported objects and new node materials.

Importing this module sets PXR_PLUGINPATH_NAME (Strata's schemas) before bpy loads, imports bpy
and puts Blender's bundled pxr on sys.path (bpy as a module leaves it off, and a USDHook that
calls context.get_stage() without it aborts the process). Never import usd-core's pxr here.
"""

import os
import sys

import strata_schema

strata_schema.register_plugins()

import bpy  # noqa: E402  (after PXR_PLUGINPATH_NAME)

BUNDLED_PXR = os.path.join(bpy.utils.resource_path("LOCAL"), "python", "lib",
                           "python%d.%d" % sys.version_info[:2], "site-packages")
if BUNDLED_PXR not in sys.path:
    sys.path.append(BUNDLED_PXR)


class StrataError(Exception):
    """A failure with a message fit for `render: error: <message>`."""


def _val(prim, name, default=None, time=None):
    attr = prim.GetAttribute(name)
    if attr and attr.HasValue():
        v = attr.Get() if time is None else attr.Get(time)
        return default if v is None else v
    return default


def _objects_of(ctx, path, types=None):
    """Objects a prim became. The prim map names an Object or its data (with merged parent
    Xforms, the parent prim maps to the Object and the child prim to its Mesh/PointCloud data),
    so data blocks are resolved to the objects that use them."""
    out = []
    for idb in ctx["prim_map"].get(path, []):
        if isinstance(idb, bpy.types.Object):
            objs = [idb]
        elif isinstance(idb, bpy.types.Material):
            objs = []
        else:
            objs = ctx["users"].get(idb.as_pointer(), [])
        for obj in objs:
            if (types is None or obj.type in types) and obj not in out:
                out.append(obj)
    return out


def _node_material(name):
    """A new material with an empty node tree, and the node helper the procedural shaders use.
    (Blender 5.0 makes materials with a node tree; use_nodes is deprecated.)"""
    import strata_materials
    mat = bpy.data.materials.new(name)
    mat.node_tree.nodes.clear()
    return mat, strata_materials._Builder(mat.node_tree)
