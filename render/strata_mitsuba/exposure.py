"""How bright the frame is, as the render settings' StrataExposureAPI asks (the Blender side's
strata_exposure.py is the reference), and the preview's tone curve.

    fixed     film exposure 2^ev: the EV a Cycles render metered and stored, or the user's.
    auto      metered on this render itself: the EV at which the preview's mean sRGB luma is
              targetLuma (Mitsuba's full image, where Cycles meters a 96 px pre-pass).
    incident  a 0.18 grey card facing the sun renders at 0.18: pi / (sun irradiance + the
              baked sky's irradiance on the card).

The preview goes through an analytic fit of AgX's base curve (the "minimal AgX" sixth-order
polynomial), not Blender's OpenColorIO AgX: close, not identical; its looks are not applied.
"""

import math

import numpy as np

ATTR = "strata:exposure:"
FALLBACKS = {"mode": "auto", "ev": 0.0, "targetLuma": 125.0, "look": "none"}
MODES = ("auto", "fixed", "incident")
EV_RANGE = (-16.0, 24.0)
EV_QUANTUM = 0.01
NOTES = {"fixed": "film exposure 2^ev, ev as the stage's render settings give it",
         "auto": "metered on this render: film exposure 2^ev such that the preview's mean "
                 "sRGB luma is targetLuma",
         "incident": "film exposure pi / (sun irradiance + the baked sky's irradiance on a "
                     "card facing the sun): a sunlit 0.18 card renders at 0.18"}


class ExposureError(Exception):
    pass


def read(settings):
    """The composed StrataExposureAPI values of the render settings (fallbacks where unset)."""
    out = dict(FALLBACKS)
    if settings is None:
        return out
    prim = settings.GetPrim()
    for key in FALLBACKS:
        a = prim.GetAttribute(ATTR + key)
        if a and a.HasAuthoredValue():
            v = a.Get()
            out[key] = float(v) if isinstance(FALLBACKS[key], float) else str(v)
    where = str(prim.GetPath())
    if out["mode"] not in MODES:
        raise ExposureError("%s.%smode: unknown mode %r (one of %s)"
                            % (where, ATTR, out["mode"], ", ".join(MODES)))
    if not EV_RANGE[0] <= out["ev"] <= EV_RANGE[1]:
        raise ExposureError("%s.%sev: %g is outside %g..%g stops"
                            % (where, ATTR, out["ev"], EV_RANGE[0], EV_RANGE[1]))
    return out


_AGX_IN = np.array([[0.842479062253094, 0.0423282422610123, 0.0423756549057051],
                    [0.0784335999999992, 0.878468636469772, 0.0784336],
                    [0.0792237451477643, 0.0791661274605434, 0.879142973793104]])
_AGX_OUT = np.array([[1.19687900512017, -0.0528968517574562, -0.0529716355144438],
                     [-0.0980208811401368, 1.15190312990417, -0.0980434501171241],
                     [-0.0990297440797205, -0.0989611768448433, 1.15107367264116]])
_MIN_EV, _MAX_EV = -12.47393, 4.026069


def agx(rgb):
    """Scene-linear Rec.709 (..., 3) to display-encoded sRGB in 0..1."""
    x = np.maximum(rgb @ _AGX_IN, 1e-10)
    x = (np.clip(np.log2(x), _MIN_EV, _MAX_EV) - _MIN_EV) / (_MAX_EV - _MIN_EV)
    x = (((((15.5 * x - 40.14) * x + 31.96) * x - 6.868) * x + 0.4298) * x + 0.1191) * x - 0.00232
    return np.clip(x @ _AGX_OUT, 0.0, 1.0)


def mean_luma(display):
    return 255.0 * float((display @ np.array([0.2126, 0.7152, 0.0722])).mean())


def meter(rgb, target):
    """The EV (quantised) at which agx(rgb x 2^ev) has mean sRGB luma `target`."""
    small = rgb[:: max(1, rgb.shape[0] // 90), :: max(1, rgb.shape[1] // 160)].reshape(-1, 3)
    lo, hi = EV_RANGE
    luma = lambda ev: mean_luma(agx(small * 2.0 ** ev))  # noqa: E731
    if luma(hi) < target:
        return hi
    if luma(lo) > target:
        return lo
    while hi - lo > EV_QUANTUM / 4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if luma(mid) < target else (lo, mid)
    return round(0.5 * (lo + hi) / EV_QUANTUM) * EV_QUANTUM


def sky_irradiance(sky_rgb, normal):
    """Luminance irradiance on a card facing `normal` (world, Z up) from a lat-long sky map
    in the layout sky.py bakes (rows from the zenith, column c at azimuth 270 - 360 (c+.5)/W)."""
    h, w = sky_rgb.shape[:2]
    elev = np.radians(90.0 - 180.0 * (np.arange(h) + 0.5) / h)
    az = np.radians(270.0 - 360.0 * (np.arange(w) + 0.5) / w)
    e, a = np.meshgrid(elev, az, indexing="ij")
    d = np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], axis=-1)
    cos = np.maximum(d @ np.asarray(normal, dtype=np.float64), 0.0)
    d_omega = (2.0 * math.pi / w) * (math.pi / h) * np.cos(e)
    lum = sky_rgb[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    return float((lum * cos * d_omega).sum())
