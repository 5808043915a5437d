"""Point-cloud files: PCD (ascii / binary / binary_compressed, any fields), PLY, XYZ.

Open3D reads PLY and XYZ but drops PCD fields it does not know (the mOSD
``label`` field), so PCD is parsed here; ``binary_compressed`` data is LZF
(Lehmann's format, as PCL writes it) and decoded by :func:`lzf_decompress`.
Normals are kept when the file has them (PCD fields ``normal_x normal_y
normal_z``, as PCL writes ``PointNormal``; PLY ``nx ny nz``): a cloud sampled
from a mesh carries its surface's normals, which the descriptors then use
instead of estimating them (:func:`perception.keypoints.surface_normals`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

_PCD_TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "<u1", ("U", 2): "<u2"}
_PCD_TYPES |= {("U", 4): "<u4", ("I", 1): "<i1", ("I", 2): "<i2", ("I", 4): "<i4"}
_PCD_TYPES |= {("U", 8): "<u8", ("I", 8): "<i8"}


@dataclass
class Cloud:
    """Points (N, 3) in metres with optional per-point integer ``labels``.

    ``index`` is each point's position in the file (pixel index for organised
    clouds), ``shape`` the file's (height, width), ``normals`` (N, 3) the
    file's surface normals if it has them."""

    points: np.ndarray
    labels: np.ndarray | None = None
    index: np.ndarray | None = None
    shape: tuple[int, int] | None = None
    meta: dict[str, str] = field(default_factory=dict)
    normals: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.points)

    def subset(self, mask: np.ndarray) -> Cloud:
        """The points selected by a boolean mask or index array."""
        pick = lambda a: None if a is None else a[mask]  # noqa: E731
        return Cloud(
            self.points[mask],
            pick(self.labels),
            pick(self.index),
            self.shape,
            self.meta,
            pick(self.normals),
        )


def lzf_decompress(data: bytes, out_len: int) -> bytes:
    """Decode LZF (liblzf ``lzf_decompress``): literal runs (ctrl < 32 copies
    ctrl+1 bytes) and back references (length ctrl>>5 [+ next byte when 7] + 2,
    offset ((ctrl & 31) << 8 | next byte) + 1), possibly overlapping."""
    out = bytearray(out_len)
    ip = op = 0
    n = len(data)
    while ip < n:
        ctrl = data[ip]
        ip += 1
        if ctrl < 32:
            ln = ctrl + 1
            out[op : op + ln] = data[ip : ip + ln]
            ip += ln
            op += ln
            continue
        ln = ctrl >> 5
        if ln == 7:
            ln += data[ip]
            ip += 1
        ref = op - ((ctrl & 0x1F) << 8) - data[ip] - 1
        ip += 1
        ln += 2
        if ref < 0 or op + ln > out_len:
            raise ValueError("corrupt LZF stream")
        period = op - ref
        if period >= ln:
            out[op : op + ln] = out[ref : ref + ln]
        else:
            reps = -(-ln // period)
            out[op : op + ln] = (out[ref:op] * reps)[:ln]
        op += ln
    if op != out_len:
        raise ValueError(f"LZF stream decoded to {op} bytes, expected {out_len}")
    return bytes(out)


def _parse_header(raw: bytes) -> tuple[dict[str, list[str]], int]:
    header: dict[str, list[str]] = {}
    pos = 0
    while True:
        end = raw.index(b"\n", pos)
        line = raw[pos:end].decode("ascii").strip()
        pos = end + 1
        if not line or line.startswith("#"):
            continue
        key, *vals = line.split()
        header[key.upper()] = vals
        if key.upper() == "DATA":
            return header, pos


def read_pcd_fields(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, list[str]]]:
    """All fields of a PCD file as arrays of length POINTS (count>1 fields get a
    second axis), and the header."""
    raw = Path(path).read_bytes()
    header, pos = _parse_header(raw)
    names, sizes, types = header["FIELDS"], header["SIZE"], header["TYPE"]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(names))]
    n = int(header["POINTS"][0])
    dtypes = [np.dtype(_PCD_TYPES[(t, int(s))]) for t, s in zip(types, sizes, strict=True)]
    kind = header["DATA"][0]
    if kind == "ascii":
        table = np.loadtxt(raw[pos:].decode("ascii").splitlines(), ndmin=2)
        cols = np.split(table, np.cumsum(counts)[:-1], axis=1)
        fields = {nm: c.astype(dt) for nm, c, dt in zip(names, cols, dtypes, strict=True)}
    elif kind == "binary":
        rec = np.dtype([(nm, dt, (c,)) for nm, dt, c in zip(names, dtypes, counts, strict=True)])
        arr = np.frombuffer(raw, dtype=rec, count=n, offset=pos)
        fields = {nm: arr[nm] for nm in names}
    elif kind == "binary_compressed":
        csize, usize = np.frombuffer(raw, dtype="<u4", count=2, offset=pos)
        data = lzf_decompress(raw[pos + 8 : pos + 8 + int(csize)], int(usize))
        fields, off = {}, 0
        for nm, dt, c in zip(names, dtypes, counts, strict=True):
            fields[nm] = np.frombuffer(data, dtype=dt, count=n * c, offset=off).reshape(n, c)
            off += n * c * dt.itemsize
    else:
        raise ValueError(f"unknown PCD DATA kind {kind!r}")
    fields = {nm: (a[:, 0] if a.ndim == 2 and a.shape[1] == 1 else a) for nm, a in fields.items()}
    return fields, header


def read_cloud(path: str | Path, *, drop_invalid: bool = True, label_field: str = "label") -> Cloud:
    """Read PCD (own parser, keeps ``label_field``), PLY or XYZ (Open3D), with the
    file's normals if every point has one (``None`` otherwise, and they are
    estimated). Points with a non-finite coordinate are dropped unless
    ``drop_invalid`` is off."""
    path = Path(path)
    if path.suffix.lower() == ".pcd":
        fields, header = read_pcd_fields(path)
        pts = np.stack([fields[c] for c in "xyz"], axis=1).astype(np.float64)
        labels = fields[label_field].astype(np.int64) if label_field in fields else None
        width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
        names = ("normal_x", "normal_y", "normal_z")
        normals = (
            np.stack([fields[c] for c in names], axis=1).astype(np.float64)
            if all(c in fields for c in names)
            else None
        )
        cloud = Cloud(pts, labels, np.arange(len(pts)), (height, width), normals=normals)
    else:
        import open3d as o3d

        pcd = o3d.io.read_point_cloud(str(path))
        pts = np.asarray(pcd.points, dtype=np.float64)
        normals = np.asarray(pcd.normals, dtype=np.float64) if pcd.has_normals() else None
        cloud = Cloud(pts, None, np.arange(len(pts)), (1, len(pts)), normals=normals)
    if drop_invalid:
        cloud = cloud.subset(np.isfinite(cloud.points).all(axis=1))
    n = cloud.normals
    if n is not None and not (np.isfinite(n).all() and np.linalg.norm(n, axis=1).min() > 0):
        cloud.normals = None  # some points lack a normal: estimate them all instead
    return cloud


def _records(
    points: np.ndarray,
    normals: np.ndarray | None,
    labels: np.ndarray | None,
    normal_names: tuple[str, str, str],
    label_type: str,
) -> np.ndarray:
    """One float32 record per point: x y z, the normals if given, then the label."""
    cols = [(c, "<f4") for c in "xyz"]
    if normals is not None:
        cols += [(c, "<f4") for c in normal_names]
    if labels is not None:
        cols.append(("label", label_type))
    rec = np.zeros(len(points), dtype=cols)
    for i, c in enumerate("xyz"):
        rec[c] = points[:, i]
    if normals is not None:
        for i, c in enumerate(normal_names):
            rec[c] = normals[:, i]
    if labels is not None:
        rec["label"] = labels
    return rec


def write_pcd(
    path: str | Path,
    points: np.ndarray,
    labels: np.ndarray | None = None,
    normals: np.ndarray | None = None,
) -> None:
    """Write a binary PCD with fields ``x y z`` (float32), optional ``normal_x
    normal_y normal_z`` (float32) and optional ``label`` (uint32)."""
    rec = _records(points, normals, labels, ("normal_x", "normal_y", "normal_z"), "<u4")
    names = rec.dtype.names
    n = len(rec)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
        f"FIELDS {' '.join(names)}\nSIZE {' '.join('4' for _ in names)}\n"
        f"TYPE {' '.join('U' if c == 'label' else 'F' for c in names)}\n"
        f"COUNT {' '.join('1' for _ in names)}\nWIDTH {n}\nHEIGHT 1\n"
        f"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n"
    )
    Path(path).write_bytes(header.encode("ascii") + rec.tobytes())


def write_ply(
    path: str | Path,
    points: np.ndarray,
    labels: np.ndarray | None = None,
    normals: np.ndarray | None = None,
) -> None:
    """Write a binary little-endian PLY with float x y z, optional float
    ``nx ny nz`` and optional int ``label``."""
    rec = _records(points, normals, labels, ("nx", "ny", "nz"), "<i4")
    props = "".join(f"property {'int' if c == 'label' else 'float'} {c}\n" for c in rec.dtype.names)
    header = f"ply\nformat binary_little_endian 1.0\nelement vertex {len(rec)}\n{props}end_header\n"
    Path(path).write_bytes(header.encode("ascii") + rec.tobytes())
