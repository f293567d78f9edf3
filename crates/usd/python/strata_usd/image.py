"""Reading images through OpenImageIO, for tests and tools (writing is pure Rust)."""

import numpy as np

from strata_usd.env import record


@record
class ImagePart:
    """One part of an image file: its channels as an (H, W, C) float64 array, and the value
    that stands for 1 in the file's own type (255 for 8-bit, 1.0 for float)."""
    name: str
    channels: list
    pixels: np.ndarray
    full_scale: float


def read_image(path):
    """Every channel of an image (or of each EXR part) as float64, read in its own type and
    not normalised, so 32-bit ids stay exact: an ImagePart per part."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise IOError(f"cannot read {path}: {oiio.geterror()}")
    parts = []
    index = 0
    while inp.seek_subimage(index, 0):
        spec = inp.spec()
        pixels = inp.read_image(spec.format)
        kind = np.asarray(pixels).dtype
        full_scale = float(np.iinfo(kind).max) if np.issubdtype(kind, np.integer) else 1.0
        parts.append(ImagePart(spec.getattribute("name") or "", list(spec.channelnames),
                               np.ascontiguousarray(pixels, dtype=np.float64), full_scale))
        index += 1
    inp.close()
    return parts
