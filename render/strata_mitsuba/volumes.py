"""UsdVol.Volume: a stated gap for now (see render/README.md)."""


def translate(prim, t, gaps, options, out_dir):
    gaps.add("UsdVol.Volume (OpenVDB fields)", str(prim.GetPath()))
    return None
