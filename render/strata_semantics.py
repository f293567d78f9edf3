"""Semantics and instance ids: the labels the importer drops, put back on every renderable
object, and the instancers' ids as per-point attributes."""

from strata_common import StrataError, _objects_of

# The Object Index pass and the instance-id attributes start at 1; 0 is "nothing" (the sky).
INSTANCE_ID_ATTRS = ("strata_instance_id_lo", "strata_instance_id_hi")
INSTANCE_INDEX_ATTR = "strata_instance_index"


RENDERABLE = {"MESH", "POINTCLOUD", "CURVES", "VOLUME", "CURVE", "SURFACE", "META", "FONT"}


def _collection_info_nodes(obj):
    return [n for m in obj.modifiers if m.type == "NODES" and m.node_group
            for n in m.node_group.nodes if n.bl_idname == "GeometryNodeCollectionInfo"]


def fix_instancer_prototypes(scene, ctx):
    """Only checks. Trap (measured): a PointInstancer with a typeless ancestor (`def "X"`, no
    type) imports as a point cloud whose Collection Info names no collection, so it instances
    nothing, and its prototypes stay ordinary visible objects. Raises, naming the ancestor."""
    for path, inst in sorted(ctx["info"]["instancers"].items()):
        for obj in _objects_of(ctx, path, {"POINTCLOUD"}):
            nodes = _collection_info_nodes(obj)
            if nodes and all(n.inputs["Collection"].default_value is not None for n in nodes):
                continue
            cause = ""
            if inst.get("typeless_ancestor"):
                cause = ("; its ancestor %s has no type, and Blender 5.0.1 then drops an "
                         "instancer's prototypes (define it as a Scope or Xform)"
                         % inst["typeless_ancestor"])
            raise StrataError("PointInstancer %s imported without its prototypes%s"
                              % (path, cause))
    return sorted(ctx["info"]["instancers"])


def prim_instance_id(path):
    """Stable instance id of a plain prim: FNV-1a 64 of its path, sign bit cleared. (A
    PointInstancer's instances use its `ids` entries.)"""
    h = 0xCBF29CE484222325
    for b in path.encode("utf-8"):
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h & 0x7FFFFFFFFFFFFFFF


def _class_of(labels, path):
    p = path
    while p and p != "/":
        if p in labels:
            return labels[p]
        p = p.rsplit("/", 1)[0] or "/"
    return None


def split_id(i):
    """int64 -> (lo, hi) signed int32 halves (Blender has no 64-bit attribute)."""
    u = i & 0xFFFFFFFFFFFFFFFF
    lo, hi = u & 0xFFFFFFFF, u >> 32
    return (lo - (1 << 32) if lo >= 1 << 31 else lo), (hi - (1 << 32) if hi >= 1 << 31 else hi)


def join_id(lo, hi):
    u = ((hi & 0xFFFFFFFF) << 32) | (lo & 0xFFFFFFFF)
    return u - (1 << 64) if u >= 1 << 63 else u


def fix_semantics(scene, ctx):
    """Trap: the importer drops UsdSemantics labels. Put on every renderable object:
    strata_prim_path, strata_class (the nearest labelled ancestor-or-self prim), strata_instance_id
    (decimal string: ids are 64-bit, Blender int properties 32-bit) and pass_index (1.. in
    prim-path order; the Object Index pass). A PointInstancer (imported as a point cloud with a
    geometry-nodes Instance on Points modifier) gets per-point INT attributes
    strata_instance_id_lo/_hi (its `ids`, split) and strata_instance_index (the id's index),
    which propagate to the instances; its prototype objects share its pass_index."""
    info = ctx["info"]
    labels = info["labels"]
    owners = {}
    for path in sorted(ctx["prim_map"]):
        for obj in _objects_of(ctx, path):
            if obj.type in RENDERABLE:
                # The deepest prim that maps to the object names it (merged parent xforms map
                # the parent and the child to one object).
                if obj.name not in owners or len(path) > len(owners[obj.name][0]):
                    owners[obj.name] = (path, obj)
    result = {}
    instancer_index = {}
    index = 0
    protos = [p for inst in info["instancers"].values() for p in inst["prototypes"]]
    for path, obj in sorted(owners.values(), key=lambda po: po[0]):
        cls = _class_of(labels, path)
        if not any(path == p or path.startswith(p + "/") for p in protos):
            index += 1   # prototypes take their instancer's index below
        obj["strata_prim_path"] = path
        obj["strata_class"] = cls or ""
        obj["strata_instance_id"] = str(prim_instance_id(path))
        obj.pass_index = index
        result[path] = obj
        if path in info["instancers"] and obj.type == "POINTCLOUD":
            ids = info["instancers"][path]["ids"]
            pc = obj.data
            n = len(pc.points)
            if n != len(ids):
                raise StrataError("%s: %d points imported but %d ids" % (path, n, len(ids)))
            halves = [split_id(i) for i in ids]
            for name, vals in ((INSTANCE_ID_ATTRS[0], [h[0] for h in halves]),
                               (INSTANCE_ID_ATTRS[1], [h[1] for h in halves]),
                               (INSTANCE_INDEX_ATTR, list(range(n)))):
                a = pc.attributes.get(name) or pc.attributes.new(name, "INT", "POINT")
                a.data.foreach_set("value", vals)
            obj["strata_instance_id"] = ""   # per point, see the attributes
            obj["strata_instance_count"] = n
            instancer_index[path] = (index, cls)
    # Prototypes of an instancer: its pass index, and its class unless they carry their own.
    for ipath, (pidx, icls) in instancer_index.items():
        for proto in info["instancers"][ipath]["prototypes"]:
            for path, obj in result.items():
                if path == proto or path.startswith(proto + "/"):
                    obj.pass_index = pidx
                    obj["strata_instancer"] = ipath
                    if not obj["strata_class"]:
                        obj["strata_class"] = icls or ""
    return result
