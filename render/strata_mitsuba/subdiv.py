"""Uniform Catmull-Clark refinement of a polygon mesh, in numpy.

usd-core has no OpenSubdiv binding, so meshes whose `subdivisionScheme` is catmullClark are
refined here: smooth interior rules, boundary edges kept sharp (OpenSubdiv's default
`edgeAndCorner` boundary interpolation), face-varying data interpolated linearly inside each
face (its `linear` face-varying rule). Creases and corners are not read (a stated gap).
"""

import numpy as np


def refine(points, counts, indices, corner_data, levels):
    """`levels` rounds of Catmull-Clark. `corner_data`: arrays with one row per face corner.
    Returns (points, counts, indices, corner_data) of the refined, all-quad mesh."""
    for _ in range(levels):
        points, counts, indices, corner_data = _once(points, counts, indices, corner_data)
    return points, counts, indices, corner_data


def _once(points, counts, indices, corner_data):
    counts = np.asarray(counts, dtype=np.int64)
    v = np.asarray(indices, dtype=np.int64)
    p = np.asarray(points, dtype=np.float64)
    nv, nf, nc = len(p), len(counts), len(v)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    face_of = np.repeat(np.arange(nf), counts)
    local = np.arange(nc) - start[face_of]
    nxt = start[face_of] + (local + 1) % counts[face_of]
    prv = start[face_of] + (local - 1) % counts[face_of]

    face_pt = np.add.reduceat(p[v], start, axis=0) / counts[:, None]
    a, b = v, v[nxt]
    keys = np.minimum(a, b) * nv + np.maximum(a, b)
    edge_keys, edge_of = np.unique(keys, return_inverse=True)
    ne = len(edge_keys)
    e0, e1 = edge_keys // nv, edge_keys % nv
    faces_per_edge = np.bincount(edge_of, minlength=ne)
    boundary = faces_per_edge != 2
    face_sum = np.zeros((ne, 3))
    np.add.at(face_sum, edge_of, face_pt[face_of])
    mid = 0.5 * (p[e0] + p[e1])
    edge_pt = np.where(boundary[:, None], mid,
                       (p[e0] + p[e1] + face_sum) / (2.0 + faces_per_edge[:, None]))

    # Interior vertices: (F + 2R + (n - 3) P) / n over the n incident edges.
    valence = np.bincount(e0, minlength=nv) + np.bincount(e1, minlength=nv)
    r_sum = np.zeros((nv, 3))
    np.add.at(r_sum, e0, mid)
    np.add.at(r_sum, e1, mid)
    f_sum = np.zeros((nv, 3))
    np.add.at(f_sum, v, face_pt[face_of])
    f_count = np.bincount(v, minlength=nv)
    n = np.maximum(valence, 1)[:, None]
    vert_pt = (f_sum / np.maximum(f_count, 1)[:, None] + 2.0 * r_sum / n + (n - 3.0) * p) / n
    # Boundary vertices: 3/4 P + 1/8 of each boundary neighbour; corners (one face, or other
    # than two boundary edges) stay where they are (edgeAndCorner).
    be0, be1 = e0[boundary], e1[boundary]
    b_count = np.bincount(be0, minlength=nv) + np.bincount(be1, minlength=nv)
    b_sum = np.zeros((nv, 3))
    np.add.at(b_sum, be0, p[be1])
    np.add.at(b_sum, be1, p[be0])
    on_boundary = b_count > 0
    smooth_boundary = (b_count == 2) & (f_count > 1)
    vert_pt = np.where(on_boundary[:, None], p, vert_pt)
    vert_pt = np.where(smooth_boundary[:, None], 0.75 * p + 0.125 * b_sum, vert_pt)
    isolated = valence == 0
    vert_pt[isolated] = p[isolated]

    new_points = np.concatenate([vert_pt, edge_pt, face_pt])
    quad = np.stack([v, nv + edge_of, nv + ne + face_of, nv + edge_of[prv]], axis=1)
    new_data = []
    for d in corner_data:
        d = np.asarray(d, dtype=np.float64)
        centre = (np.add.reduceat(d, start, axis=0) / counts[:, None])[face_of]
        new_data.append(np.stack([d, 0.5 * (d + d[nxt]), centre, 0.5 * (d[prv] + d)],
                                 axis=1).reshape(-1, d.shape[1]))
    return new_points, np.full(nc, 4), quad.reshape(-1), new_data
