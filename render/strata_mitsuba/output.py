"""The render's files, written into a temporary folder beside the real one and renamed into
place at the end: an interrupted run leaves the previous render-mitsuba/ as it was."""

import json
import os
import shutil

import numpy as np


def partial_dir(out):
    """Where a render is written before it becomes `out`."""
    parent, name = os.path.split(os.path.abspath(out))
    return os.path.join(parent, ".%s.partial-%d" % (name, os.getpid()))


def repair_non_finite(rgb):
    """`rgb` with each pixel that holds a NaN or infinity (Mitsuba accumulates a rare invalid
    path sample into its pixel; Cycles drops such samples) replaced by the mean of its finite
    3x3 neighbours, and how many pixels that was."""
    bad = ~np.isfinite(rgb).all(axis=2)
    count = int(bad.sum())
    if count == 0:
        return rgb, 0
    clean = np.where(bad[:, :, None], 0.0, rgb)
    weight = (~bad).astype(np.float64)
    padded, wpad = np.pad(clean, ((1, 1), (1, 1), (0, 0))), np.pad(weight, 1)
    h, w = bad.shape
    total = sum(padded[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3))
    n = sum(wpad[dy:dy + h, dx:dx + w] for dy in range(3) for dx in range(3))
    mean = total / np.maximum(n, 1.0)[:, :, None]
    return np.where(bad[:, :, None], mean, rgb), count


def write_exr(path, array, channels):
    import mitsuba as mi
    arr = np.ascontiguousarray(array, dtype=np.float32)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    # A one-channel Y bitmap would be written as "Y" whatever its name: MultiChannel keeps it.
    fmt = {1: mi.Bitmap.PixelFormat.MultiChannel, 3: mi.Bitmap.PixelFormat.RGB}[arr.shape[2]]
    mi.Bitmap(arr, pixel_format=fmt, channel_names=list(channels)).write(path)


def write_png(path, display):
    import mitsuba as mi
    arr = np.ascontiguousarray(np.clip(np.rint(display * 255.0), 0, 255).astype(np.uint8))
    mi.Bitmap(arr, pixel_format=mi.Bitmap.PixelFormat.RGB).write(path)


def write_json(path, value):
    with open(path, "w") as f:
        json.dump(value, f, indent=2, sort_keys=True)
        f.write("\n")


def commit(tmp, out):
    """`tmp` becomes `out`; the old `out` is removed only after the new one is in place."""
    old = None
    if os.path.exists(out):
        old = tmp + ".old"
        os.replace(out, old)
    os.replace(tmp, out)
    if old:
        shutil.rmtree(old, ignore_errors=True)
