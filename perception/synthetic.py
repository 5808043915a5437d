"""Procedural household objects made of labelled parts, seen by a simulated depth camera.

Each category builds an object from primitive surfaces (cylinders, frusta,
spherical shells, boxes, tori, ellipsoid caps) with per-instance variation of
size and proportions, in metres, upright on the z = 0 table plane. A view is
rendered like a Kinect: a camera at a random azimuth/elevation looks at the
object, points are projected to a pixel grid and only the nearest surface
point per pixel is kept (hidden-surface removal by z-buffer), so density falls
with distance and surface slant; depth noise grows with range (σ(z) =
0.0012 + 0.0019 (z − 0.4)², Nguyen et al. 2012) and grazing-angle points drop
out. Every point keeps its part label. Everything is deterministic by seed.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

Surface = tuple[np.ndarray, np.ndarray]  # (points, outward normals)


@dataclass(frozen=True)
class View:
    """One partial view: points in the camera frame (metres), part index per point."""

    points: np.ndarray
    parts: np.ndarray
    category: str
    part_names: tuple[str, ...]
    instance: int
    view: int
    normals: np.ndarray | None = None
    """The surface's outward normals at the points (whole models, sampled from
    the object's surfaces); ``None`` for camera views, as from a depth sensor."""


# -- primitive surfaces (local frame, axis along +z from z=0) ---------------------------
def _frustum(rng, n, r0, r1, h, inward=False) -> Surface:
    theta = rng.uniform(0, 2 * np.pi, n)
    s = rng.uniform(0, 1, n)
    if r0 != r1:  # area-uniform along the slant
        s = (np.sqrt(r0**2 + s * (r1**2 - r0**2)) - r0) / (r1 - r0)
    r = r0 + s * (r1 - r0)
    pts = np.stack([r * np.cos(theta), r * np.sin(theta), s * h], axis=1)
    nrm = np.stack([np.cos(theta), np.sin(theta), np.full(n, (r0 - r1) / h)], axis=1)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    return pts, -nrm if inward else nrm


def _disc(rng, n, r, z, up=True, r_in=0.0) -> Surface:
    theta = rng.uniform(0, 2 * np.pi, n)
    rad = np.sqrt(rng.uniform(r_in**2, r**2, n))
    pts = np.stack([rad * np.cos(theta), rad * np.sin(theta), np.full(n, z)], axis=1)
    nrm = np.zeros((n, 3))
    nrm[:, 2] = 1.0 if up else -1.0
    return pts, nrm


def _shell(rng, n, r, depth, inward=False) -> Surface:
    """Spherical cap of radius r hanging below z = depth (a bowl of that depth)."""
    cos_max = 1 - depth / r
    u = rng.uniform(cos_max, 1.0, n)
    theta = rng.uniform(0, 2 * np.pi, n)
    s = np.sqrt(1 - u**2)
    nrm = np.stack([s * np.cos(theta), s * np.sin(theta), -u], axis=1)
    pts = r * nrm + np.array([0, 0, r])
    return pts, -nrm if inward else nrm


def _box(rng, n, size) -> Surface:
    size = np.asarray(size, dtype=float)
    areas = np.array([size[1] * size[2], size[0] * size[2], size[0] * size[1]]).repeat(2)
    face = rng.choice(6, n, p=areas / areas.sum())
    pts = rng.uniform(-0.5, 0.5, (n, 3)) * size
    axis, sign = face // 2, np.where(face % 2 == 0, -1.0, 1.0)
    pts[np.arange(n), axis] = sign * size[axis] / 2
    nrm = np.zeros((n, 3))
    nrm[np.arange(n), axis] = sign
    return pts + np.array([0, 0, size[2] / 2]), nrm


def _torus_arc(rng, n, big_r, small_r, arc) -> Surface:
    """Torus in the xz plane around the origin, major angle in [-arc/2, arc/2]."""
    u = rng.uniform(-arc / 2, arc / 2, n)
    v = rng.uniform(0, 2 * np.pi, n)
    centre = np.stack([big_r * np.cos(u), np.zeros(n), big_r * np.sin(u)], axis=1)
    nrm = np.stack([np.cos(v) * np.cos(u), np.sin(v), np.cos(v) * np.sin(u)], axis=1)
    return centre + small_r * nrm, nrm


def _ellipsoid_cap(rng, n, a, b, depth, inward=False) -> Surface:
    """Lower half of an ellipsoid with semi-axes (a, b, depth), rim at z = depth."""
    sph_p, sph_n = _shell(rng, n, 1.0, 1.0, inward)
    scale = np.array([a, b, depth])
    pts = (sph_p - np.array([0, 0, 1.0])) * scale + np.array([0, 0, depth])
    nrm = sph_n / scale
    return pts, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)


def _place(surface: Surface, offset=(0, 0, 0), rot: np.ndarray | None = None) -> Surface:
    pts, nrm = surface
    if rot is not None:
        pts, nrm = pts @ rot.T, nrm @ rot.T
    return pts + np.asarray(offset, dtype=float), nrm


def _rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


_LIE = _rot_y(np.pi / 2)  # axis +z → +x: long things lie on the table

# -- categories: each returns {part name: [surfaces]} -----------------------------------
Parts = dict[str, list[Surface]]


def _mug(rng, n) -> Parts:
    r, h = rng.uniform(0.035, 0.05), rng.uniform(0.08, 0.11)
    hr = rng.uniform(0.3, 0.4) * h
    return {
        "body": [
            _frustum(rng, n, r, r, h),
            _frustum(rng, n // 2, 0.93 * r, 0.93 * r, h, True),
            _disc(rng, n // 4, r, 0.0, up=False),
            _disc(rng, n // 4, 0.93 * r, 0.1 * h),
        ],
        "handle": [
            _place(
                _torus_arc(rng, n // 3, hr, rng.uniform(0.006, 0.01), np.pi * 1.1), (r, 0, h / 2)
            )
        ],
    }


def _cup(rng, n) -> Parts:
    r0, h = rng.uniform(0.024, 0.034), rng.uniform(0.08, 0.12)
    r1 = r0 * rng.uniform(1.3, 1.6)
    return {
        "body": [
            _frustum(rng, n, r0, r1, h),
            _frustum(rng, n // 2, 0.93 * r0, 0.95 * r1, h, True),
            _disc(rng, n // 4, r0, 0.0, up=False),
            _disc(rng, n // 4, 0.93 * r0, 0.05 * h),
        ]
    }


def _bowl(rng, n) -> Parts:
    r = rng.uniform(0.06, 0.1)
    depth = r * rng.uniform(0.5, 0.8)
    foot = 0.4 * r * rng.uniform(0.8, 1.1)
    return {
        "body": [
            _shell(rng, n, r, depth),
            _place(_shell(rng, n, 0.95 * r, depth * 0.95, True), (0, 0, 0.05 * depth)),
        ],
        "foot": [_frustum(rng, n // 4, foot, foot, 0.01), _disc(rng, n // 6, foot, 0.0, False)],
    }


def _bottle(rng, n) -> Parts:
    r, h = rng.uniform(0.028, 0.045), rng.uniform(0.14, 0.22)
    rn, sh, hn = r * rng.uniform(0.3, 0.45), rng.uniform(0.03, 0.05), rng.uniform(0.03, 0.06)
    hc = rng.uniform(0.015, 0.025)
    return {
        "body": [_frustum(rng, n, r, r, h), _disc(rng, n // 5, r, 0.0, up=False)],
        "neck": [
            _place(_frustum(rng, n // 3, r, rn, sh), (0, 0, h)),
            _place(_frustum(rng, n // 5, rn, rn, hn), (0, 0, h + sh)),
        ],
        "cap": [
            _place(_frustum(rng, n // 6, 1.15 * rn, 1.15 * rn, hc), (0, 0, h + sh + hn)),
            _disc(rng, n // 10, 1.15 * rn, h + sh + hn + hc),
        ],
    }


def _can(rng, n) -> Parts:
    r, h = rng.uniform(0.03, 0.036), rng.uniform(0.1, 0.125)
    return {
        "body": [_frustum(rng, n, r, r, h), _disc(rng, n // 5, r, 0.0, up=False)],
        "lid": [_disc(rng, n // 4, r, h)],
    }


def _plate(rng, n) -> Parts:
    r = rng.uniform(0.1, 0.14)
    rb = r * rng.uniform(0.55, 0.7)
    hr = rng.uniform(0.012, 0.025)
    return {
        "base": [_disc(rng, n, rb, 0.003), _disc(rng, n // 2, rb, 0.0, up=False)],
        "rim": [
            _place(_frustum(rng, n, rb, r, hr, True), (0, 0, 0.003)),
            _frustum(rng, n // 2, rb, r, hr + 0.003),
        ],
    }


def _legs(rng, n, w, d, h, thick) -> list[Surface]:
    inset = thick
    return [
        _place(_box(rng, n, (thick, thick, h)), (sx * (w / 2 - inset), sy * (d / 2 - inset), 0))
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]


def _table(rng, n) -> Parts:
    w, d = rng.uniform(0.6, 1.2), rng.uniform(0.5, 0.8)
    h, t = rng.uniform(0.65, 0.78), rng.uniform(0.025, 0.045)
    return {
        "top": [_place(_box(rng, 2 * n, (w, d, t)), (0, 0, h - t))],
        "legs": _legs(rng, n // 4, w, d, h - t, rng.uniform(0.04, 0.07)),
    }


def _chair(rng, n) -> Parts:
    w = rng.uniform(0.38, 0.5)
    h, t = rng.uniform(0.42, 0.48), 0.03
    bh = rng.uniform(0.35, 0.5)
    return {
        "seat": [_place(_box(rng, n, (w, w, t)), (0, 0, h - t))],
        "back": [_place(_box(rng, n, (0.03, w, bh)), (-w / 2 + 0.015, 0, h))],
        "legs": _legs(rng, n // 5, w, w, h - t, rng.uniform(0.03, 0.045)),
    }


def _lamp(rng, n) -> Parts:
    rb, hs = rng.uniform(0.06, 0.1), rng.uniform(0.25, 0.4)
    r0 = rng.uniform(0.1, 0.14)
    r1, hh = r0 * rng.uniform(0.5, 0.7), rng.uniform(0.12, 0.18)
    return {
        "base": [_frustum(rng, n // 3, rb, rb * 0.9, 0.025), _disc(rng, n // 3, rb * 0.9, 0.025)],
        "stem": [_frustum(rng, n // 3, 0.01, 0.01, hs)],
        "shade": [
            _place(_frustum(rng, n, r0, r1, hh), (0, 0, hs - 0.3 * hh)),
            _place(_frustum(rng, n // 2, r0 * 0.97, r1 * 0.97, hh, True), (0, 0, hs - 0.3 * hh)),
        ],
    }


def _knife(rng, n) -> Parts:
    lb, wb = rng.uniform(0.1, 0.15), rng.uniform(0.018, 0.028)
    lh = rng.uniform(0.09, 0.12)
    return {
        "blade": [_place(_box(rng, n, (lb, wb, 0.002)), (lb / 2, 0, 0.004))],
        "handle": [_place(_box(rng, n, (lh, 0.02, 0.014)), (-lh / 2, 0, 0))],
    }


def _hammer(rng, n) -> Parts:
    lh, rh = rng.uniform(0.25, 0.33), rng.uniform(0.012, 0.017)
    hl, hw = rng.uniform(0.1, 0.13), rng.uniform(0.022, 0.03)
    return {
        "handle": [_place(_frustum(rng, n, rh, rh, lh), (0, 0, rh), _LIE)],
        "head": [_place(_box(rng, n, (hw, hl, hw)), (lh + hw / 2, 0, rh - hw / 2))],
    }


def _spoon(rng, n) -> Parts:
    a, b = rng.uniform(0.022, 0.032), rng.uniform(0.014, 0.02)
    lh = rng.uniform(0.1, 0.14)
    return {
        "bowl": [_place(_ellipsoid_cap(rng, n, a, b, 0.008), (a, 0, 0))],
        "handle": [_place(_box(rng, n // 2, (lh, 0.011, 0.003)), (-lh / 2, 0, 0.006))],
    }


def _box_cat(rng, n) -> Parts:
    size = (rng.uniform(0.15, 0.25), rng.uniform(0.05, 0.08), rng.uniform(0.2, 0.32))
    return {"body": [_box(rng, 2 * n, size)]}


CATEGORIES: dict[str, Callable[[np.random.Generator, int], Parts]] = {
    "mug": _mug,
    "cup": _cup,
    "bowl": _bowl,
    "bottle": _bottle,
    "can": _can,
    "plate": _plate,
    "table": _table,
    "chair": _chair,
    "lamp": _lamp,
    "knife": _knife,
    "hammer": _hammer,
    "spoon": _spoon,
    "box": _box_cat,
}


def build_object(category: str, rng: np.random.Generator, density: int = 6000):
    """A dense labelled surface sample: (points, normals, part index, part names)."""
    parts = CATEGORIES[category](rng, density)
    names = tuple(parts)
    pts, nrm, lab = [], [], []
    for i, name in enumerate(names):
        for p, q in parts[name]:
            pts.append(p)
            nrm.append(q)
            lab.append(np.full(len(p), i))
    return np.concatenate(pts), np.concatenate(nrm), np.concatenate(lab), names


# -- the simulated depth camera -----------------------------------------------------------
def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Rows: camera x (right), y (down), z (forward) axes in world coordinates."""
    fwd = target - eye
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    return np.stack([right, np.cross(fwd, right), fwd])


def _zbuffer(cam_pts: np.ndarray, pixel: float) -> np.ndarray:
    """Index of the nearest point in each occupied pixel (angular size ``pixel``)."""
    uv = np.floor(cam_pts[:, :2] / cam_pts[:, 2:3] / pixel).astype(np.int64)
    uv -= uv.min(axis=0)
    key = uv[:, 0] * (uv[:, 1].max() + 1) + uv[:, 1]
    order = np.lexsort((cam_pts[:, 2], key))
    first = np.ones(len(order), dtype=bool)
    first[1:] = key[order][1:] != key[order][:-1]
    return order[first]


def render_view(
    points: np.ndarray,
    normals: np.ndarray,
    rng: np.random.Generator,
    target_points: int = 2000,
) -> tuple[np.ndarray, np.ndarray]:
    """Render one view: (camera-frame points, indices of the surface samples seen)."""
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, diag = (lo + hi) / 2, float(np.linalg.norm(hi - lo))
    az, el = rng.uniform(0, 2 * np.pi), np.radians(rng.uniform(15, 65))
    dist = max(0.6, diag * rng.uniform(1.6, 2.4))
    eye = centre + dist * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    rot = _look_at(eye, centre)
    cam = (points - eye) @ rot.T
    facing = np.einsum("ij,ij->i", normals @ rot.T, -cam) > 0
    idx = np.flatnonzero(facing)
    pixel = diag / dist / 40.0
    seen = idx[_zbuffer(cam[idx], pixel)]
    pixel *= np.sqrt(len(seen) / target_points)  # second pass at the resolution giving ~target
    seen = idx[_zbuffer(cam[idx], pixel)]
    ray = cam[seen] / np.linalg.norm(cam[seen], axis=1, keepdims=True)
    cos_inc = np.abs(np.einsum("ij,ij->i", normals[seen] @ rot.T, ray))
    keep = rng.uniform(size=len(seen)) < np.clip(cos_inc * 3.0, 0.0, 1.0)  # grazing dropout
    seen, ray = seen[keep], ray[keep]
    z = cam[seen, 2]
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    noisy = cam[seen] + ray * (rng.normal(size=len(seen)) * sigma)[:, None]
    return noisy, seen


def even_sample(points: np.ndarray, target: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of about ``target`` points spread evenly over a surface sample: one
    random point per occupied voxel, the voxel edge set (two passes, as the
    camera's pixel size) so that about ``target`` voxels are occupied; then at
    most ``target`` of them at random."""

    def per_voxel(edge: float) -> np.ndarray:
        cell = np.floor((points - points.min(axis=0)) / edge).astype(np.int64)
        key = np.ravel_multi_index(cell.T, cell.max(axis=0) + 1)
        order = np.lexsort((rng.uniform(size=len(key)), key))
        first = np.ones(len(order), dtype=bool)
        first[1:] = key[order][1:] != key[order][:-1]
        return order[first]

    edge = float(np.ptp(points, axis=0).max()) / 40.0
    for _ in range(2):  # occupied voxels of a surface scale as edge^-2
        chosen = per_voxel(edge)
        edge *= np.sqrt(len(chosen) / target)
    chosen = per_voxel(edge)
    return np.sort(rng.choice(chosen, min(target, len(chosen)), replace=False))


def _instances(categories: list[str] | None, per_category: int, seed: int):
    """Each instance of each category with its random stream: ``(category,
    instance, rng, build_object(...))``; instance ``i`` of category ``c`` depends
    only on (seed, c's name, i)."""
    for cat in categories or list(CATEGORIES):
        code = int.from_bytes(cat.encode()[:8].ljust(8, b"\0"), "little")
        for inst in range(per_category):
            rng = np.random.default_rng([seed, code, inst])
            yield cat, inst, rng, build_object(cat, rng)


def generate_dataset(
    categories: list[str] | None = None,
    per_category: int = 10,
    views: int = 3,
    seed: int = 0,
    target_points: int = 2000,
) -> list[View]:
    """``per_category`` instances of each category, ``views`` views of each;
    instance ``i`` of category ``c`` depends only on (seed, c's name, i)."""
    out = []
    for cat, inst, rng, (pts, nrm, lab, names) in _instances(categories, per_category, seed):
        for v in range(views):
            cloud, seen = render_view(pts, nrm, rng, target_points)
            out.append(View(cloud, lab[seen], cat, names, inst, v))
    return out


def generate_complete(
    categories: list[str] | None = None,
    per_category: int = 10,
    samples: int = 1,
    seed: int = 0,
    target_points: int = 2048,
) -> list[View]:
    """ShapeNet-style complete clouds (thesis §6.5): the instances of
    :func:`generate_dataset` (same ``seed``), each sampled ``samples`` times
    evenly over its whole surface (:func:`even_sample`, ``target_points``
    points), centred on the centroid, no noise, with the surface's outward
    normals at the points (as clouds sampled from ShapeNet's meshes);
    ``View.view`` numbers the samples."""
    out = []
    for cat, inst, rng, (pts, nrm, lab, names) in _instances(categories, per_category, seed):
        for v in range(samples):
            idx = even_sample(pts, target_points, rng)
            cloud = pts[idx] - pts[idx].mean(axis=0)
            out.append(View(cloud, lab[idx], cat, names, inst, v, nrm[idx]))
    return out


CLOUDS = {"views": generate_dataset, "complete": generate_complete}
"""The two kinds of synthetic cloud by name: camera views or whole models."""


def remove_labelled(out_dir: Path) -> int:
    """Remove what :func:`write_labelled` wrote into ``out_dir`` (its ``parts.json``
    and the category folders of clouds), so that a new set does not mix with an old
    one; returns how many clouds went. A folder holding anything else is refused
    (:class:`FileExistsError`, naming it) and nothing is removed."""
    if not out_dir.is_dir():
        return 0
    entries = list(out_dir.iterdir())
    folders = [e for e in entries if e.is_dir() and e.name in CATEGORIES]
    clouds = [c for folder in folders for c in folder.iterdir()]
    foreign = [e for e in entries if e not in folders and e.name != "parts.json"]
    foreign += [c for c in clouds if c.suffix not in (".pcd", ".ply") or not c.is_file()]
    if foreign:
        raise FileExistsError(
            f"{out_dir} holds {foreign[0]}, which `seewhy data synth` does not write; "
            "nothing removed"
        )
    for cloud in clouds:
        cloud.unlink()
    for folder in folders:
        folder.rmdir()
    (out_dir / "parts.json").unlink(missing_ok=True)
    return len(clouds)


def write_labelled(views: Iterable[View], out_dir: Path, fmt: str = "pcd") -> list[Path]:
    """Write ``views`` as ``seewhy data synth`` lays them out (and ``seewhy see-teach``
    reads them): ``out_dir/<category>/<instance>_<view>.<fmt>`` with each point's part
    index as its ``label`` (and the normals, if the view has them), and
    ``out_dir/parts.json`` with each category's part names in label order. Returns
    the clouds' paths."""
    from perception.io import write_pcd, write_ply

    write = {"pcd": write_pcd, "ply": write_ply}[fmt]
    paths, parts = [], {}
    for v in views:
        folder = out_dir / v.category
        folder.mkdir(parents=True, exist_ok=True)
        paths.append(folder / f"{v.instance:03d}_{v.view:02d}.{fmt}")
        write(paths[-1], v.points, v.parts, v.normals)
        parts[v.category] = list(v.part_names)
    (out_dir / "parts.json").write_text(json.dumps(parts, indent=1) + "\n")
    return paths
