"""Reads a Strata scene folder the way Infinigen's own tools do, with THEIR code (the
`infinigen` wheel in .venv-infinigen): the dataset loader, depth_to_normals,
segmentation_lookup, bounding_boxes_3d and optical_flow_warp.

Usage: read_like_infinigen.py SCENE WORKDIR. Prints one `measured ...` line per figure; any
failed check raises (non-zero exit, the reason on stderr)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from imageio.v3 import imread

from infinigen.tools.compress_masks import recover
from infinigen.tools.dataset_loader import InfinigenSceneDataset, get_frame_path, get_imagetypes_available

# Median angle between Infinigen's normals from depth and K and our SurfaceNormal_png, in
# degrees. Measured on this scene (the mountain, seed 1, 320x180): 5.31 (finite differences over one pixel
# of a fine relief, shifted half a pixel by depth_to_normals' resize); the OpenCV-axis normals
# written before gave about 160.
MAX_MEDIAN_ANGLE_DEG = 15.0

scene, work = Path(sys.argv[1]), Path(sys.argv[2])
frame = 1


def tool(name, *args):
    out = work / name
    cmd = [sys.executable, "-m", f"infinigen.tools.ground_truth.{name}", str(scene), str(frame), *args,
           "--output", str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True)
    assert run.returncode == 0, f"{name} failed: {run.stderr[-2000:]}"
    assert "doesn't match" not in run.stdout, f"{name}: {run.stdout[-2000:]}"
    return out, run.stdout


# The loader: every type there is allowed, validate() finds every file, items load.
available = get_imagetypes_available(scene)
types = sorted(t for t in available if t != "Objects_json")  # its load_any_filetype matches "json", not ".json"
expected = {"Image_png", "camview_npz", "Depth_npy", "Depth_png", "SurfaceNormal_npy", "SurfaceNormal_png",
            "InstanceSegmentation_npz", "InstanceSegmentation_png", "ObjectSegmentation_npz",
            "ObjectSegmentation_png", "Flow3D_npy", "OcclusionBoundaries_png", "Objects_json"}
assert set(available) == expected, f"types under frames/: {sorted(available)}"
ds = InfinigenSceneDataset(scene, data_types=types)
assert ds.framebounds_inclusive == (1, 2), ds.framebounds_inclusive
assert len(ds) >= 1
ds.validate()
H, W = imread(get_frame_path(scene, 0, 1, "Image_png")).shape[:2]
for i in (0, 1):
    item = ds[i]
    assert item["Image_png"].shape == (H, W, 3) and item["Image_png"].dtype == np.uint8
    assert item["Depth_npy"].shape == (H, W) and item["Depth_npy"].dtype == np.float32
    assert item["SurfaceNormal_npy"].shape == (H, W, 3) and item["SurfaceNormal_npy"].dtype == np.float32
    assert item["Flow3D_npy"].shape == (H, W, 3) and item["Flow3D_npy"].dtype == np.float32
    assert item["SurfaceNormal_png"].shape == (H, W, 3) and item["SurfaceNormal_png"].dtype == np.uint8
    assert item["OcclusionBoundaries_png"].shape == (H, W)
    obj = recover(item["ObjectSegmentation_npz"])
    inst = recover(item["InstanceSegmentation_npz"])
    assert obj.shape == (H, W) and obj.dtype == np.int32, (obj.shape, obj.dtype)
    assert inst.shape == (H, W, 3) and inst.dtype == np.int32, (inst.shape, inst.dtype)
    cam = item["camview_npz"]
    assert cam["K"].shape == (3, 3) and cam["T"].shape == (4, 4) and list(cam["HW"]) == [H, W]
    # Infinigen's axes (+X right, +Y up, +Z backward): the ground below faces up, and every
    # surface faces the camera (its normal against the ray to the point).
    n, d = item["SurfaceNormal_npy"], item["Depth_npy"]
    assert np.median(n[H - 1, :, 1]) > 0.3, n[H - 1, ::40]
    u, v = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    K = cam["K"]
    ray = np.stack(((u - K[0, 2]) / K[0, 0], -(v - K[1, 2]) / K[1, 1], -np.ones_like(u)), axis=-1)
    hit = np.isfinite(d)
    facing = float(np.mean(np.sum(n * ray, axis=-1)[hit] < 0))
    assert facing > 0.99, f"only {facing:.3f} of the normals face the camera"

# Normals from depth and K (depth_to_normals' B.png) against ours (its C.png).
out, _ = tool("depth_to_normals")
b = imread(out / "B.png").astype(np.float64) / 255 * 2 - 1
c = imread(out / "C.png").astype(np.float64) / 255 * 2 - 1
depth = np.load(get_frame_path(scene, 0, frame, "Depth_npy"))
valid = np.isfinite(depth) & (np.linalg.norm(b, axis=-1) > 0.5) & (np.linalg.norm(c, axis=-1) > 0.5)
cos = np.sum(b * c, axis=-1) / np.linalg.norm(b, axis=-1) / np.linalg.norm(c, axis=-1)
median = float(np.degrees(np.median(np.arccos(np.clip(cos[valid], -1, 1)))))
print(f"measured depth_to_normals median angle {median:.2f} deg over {int(valid.sum())} pixels")
assert valid.sum() > H * W // 4, valid.sum()
assert median < MAX_MEDIAN_ANGLE_DEG, f"median angle {median:.1f} deg"

# Segmentation lookup and 3D boxes for a class query: they find it and draw.
for name, args in (("segmentation_lookup", ("--query", "boulder", "--boxes")),
                   ("bounding_boxes_3d", ("--query", "boulder"))):
    out, stdout = tool(name, *args)
    a, b = imread(out / "A.png"), imread(out / "B.png")
    drawn = int(np.any(a != b, axis=-1).sum())
    print(f"measured {name} pixels drawn {drawn}")
    assert drawn > 0, f"{name} drew nothing: {stdout[-500:]}"

# Every boulder pixel's object_index names a boulder prim, and its instance is listed.
objects = json.loads(get_frame_path(scene, 0, frame, "Objects_json").read_text())
by_index = {o["object_index"]: o for o in objects}
obj = recover(np.load(get_frame_path(scene, 0, frame, "ObjectSegmentation_npz")))
inst = recover(np.load(get_frame_path(scene, 0, frame, "InstanceSegmentation_npz")))
seen = set(np.unique(obj)) - {0}
assert seen == set(by_index), f"objects seen {sorted(seen)} vs listed {sorted(by_index)}"
boulders = [o for o in objects if "boulder" in o["name"].lower()]
assert boulders, [o["name"] for o in objects]
for o in boulders:
    assert o["name"].startswith("/World/Scatter/boulder"), o["name"]
    assert len(o["model_matrices"]) == len(o["instance_ids"]) >= 1
    mask = obj == o["object_index"]
    listed = {tuple(t) for t in o["instance_ids"]}
    pixels = {tuple(t) for t in inst[mask]}
    assert pixels == listed, f"{o['name']}: instances seen {len(pixels)}, listed {len(listed)}"
    for m in o["model_matrices"]:
        assert np.allclose(np.asarray(m)[3], [0, 0, 0, 1])
boulder_pixels = np.isin(obj, [o["object_index"] for o in boulders])
for index in np.unique(obj[boulder_pixels]):
    assert "boulder" in by_index[int(index)]["name"]
print(f"measured boulder pixels {int(boulder_pixels.sum())} in {len(boulders)} objects")

# Optical flow warps frame 2's image back onto frame 1.
out, _ = tool("optical_flow_warp")
assert imread(out / "B.png").shape == (H, W, 3)
print("ok")
