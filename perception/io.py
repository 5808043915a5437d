"""Point-cloud files: PCD (ascii / binary / binary_compressed, any fields), PLY, XYZ.

Open3D reads PLY and XYZ but drops PCD fields it does not know (the mOSD
``label`` field), so PCD is parsed here; ``binary_compressed`` data is LZF
(Lehmann's format, as PCL writes it) and decoded by :func:`lzf_decompress`.
Per-point labels are read from a PCD field or a PLY vertex property (``label``,
as ``seewhy data synth`` writes them). Normals are kept when the file has them
(PCD fields ``normal_x normal_y normal_z``, as PCL writes ``PointNormal``; PLY
``nx ny nz``): a cloud sampled
from a mesh carries its surface's normals, which the descriptors then use
instead of estimating them (:func:`perception.keypoints.surface_normals`).

A file that is not what its format says (a header line PCL would not write, a
data line with the wrong number of values, data that ends before the points
the header declares, an unknown suffix, no points at all) raises
:class:`perception.io_checks.CloudFormatError` naming the file, the line and the
problem: nothing is returned half-read.  PLY and XYZ files are checked by
:mod:`perception.io_checks` before Open3D reads them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from perception.io_checks import (
    CloudFormatError,
    check_count,
    check_number_lines,
    check_ply,
    check_xyz,
    header_lines,
    ply_header,
)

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


_PCD_KEYS = ("VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS")
_PCD_REQUIRED = ("FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS")


@dataclass
class PcdHeader:
    """A PCD header: ``values[key]`` as written, ``lines[key]`` the line that says it,
    ``offset`` where the data starts and ``length`` the header's number of lines."""

    path: Path
    values: dict[str, list[str]]
    lines: dict[str, int]
    offset: int
    length: int

    def error(self, key: str, problem: str) -> CloudFormatError:
        return CloudFormatError(self.path, problem, self.lines.get(key))

    def integers(self, key: str) -> list[int]:
        """The values of ``key``: integers, none negative (sizes, counts, dimensions)."""
        try:
            got = [int(v) for v in self.values[key]]
        except ValueError:
            raise self.error(key, f"{key} must be integers: {' '.join(self.values[key])}") from None
        if any(v < 0 for v in got):
            raise self.error(key, f"{key} must not be negative: {' '.join(self.values[key])}")
        return got

    def integer(self, key: str) -> int:
        got = self.integers(key)
        if len(got) != 1:
            raise self.error(key, f"{key} must be one integer")
        return got[0]


def _pcd_header(path: Path, raw: bytes) -> PcdHeader:
    """Parse and check the header of a PCD file (PCL's ``.PCD v0.7``)."""
    values: dict[str, list[str]] = {}
    lines: dict[str, int] = {}
    for number, text, offset in header_lines(path, raw):
        if not text or text.startswith("#"):
            continue
        key, *vals = text.split()
        key = key.upper()
        if key not in _PCD_KEYS and key != "DATA":
            raise CloudFormatError(path, f"{text[:40]!r} is not a PCD header line", number)
        values[key], lines[key] = vals, number
        if key == "DATA":
            header = PcdHeader(path, values, lines, offset, number)
            missing = [k for k in _PCD_REQUIRED if k not in values]
            if missing:
                raise header.error("DATA", f"the header lacks {', '.join(missing)}")
            return header
    raise CloudFormatError(path, "the header ends without a DATA line")


def _pcd_layout(header: PcdHeader) -> tuple[list[str], list[np.dtype], list[int], int]:
    """``(names, dtypes, counts, points)`` of a checked header."""
    names = header.values["FIELDS"]
    sizes = header.integers("SIZE")
    types = header.values["TYPE"]
    counts = header.integers("COUNT") if "COUNT" in header.values else [1] * len(names)
    for key, got in (("SIZE", sizes), ("TYPE", types), ("COUNT", counts)):
        if len(got) != len(names):
            raise header.error(key, f"{len(names)} FIELDS but {len(got)} {key} entries")
    dtypes = []
    for name, t, size in zip(names, types, sizes, strict=True):
        if (t, size) not in _PCD_TYPES:
            raise header.error("TYPE", f"field {name!r}: TYPE {t} of SIZE {size} is not a PCD type")
        dtypes.append(np.dtype(_PCD_TYPES[(t, size)]))
    n, width, height = (header.integer(k) for k in ("POINTS", "WIDTH", "HEIGHT"))
    if n != width * height:
        raise header.error("POINTS", f"POINTS {n} is not WIDTH × HEIGHT = {width * height}")
    return names, dtypes, counts, n


def _pcd_ascii(header: PcdHeader, raw: bytes, counts: list[int], n: int) -> np.ndarray:
    """The ascii data as a (POINTS, Σ COUNT) table, checked by :func:`check_number_lines`."""
    lines = raw[header.offset :].split(b"\n")
    width = sum(counts)
    rows = check_number_lines(header.path, lines, header.length + 1, width, count=n, noun="points")
    return np.array(rows, dtype=np.float64).reshape(n, width)


def read_pcd_fields(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, list[str]]]:
    """All fields of a PCD file as arrays of length POINTS (count>1 fields get a
    second axis), and the header.  A malformed file raises :class:`CloudFormatError`."""
    path = Path(path)
    raw = path.read_bytes()
    header = _pcd_header(path, raw)
    names, dtypes, counts, n = _pcd_layout(header)
    kind = header.values["DATA"][0] if header.values["DATA"] else ""
    pos = header.offset
    if kind == "ascii":
        table = _pcd_ascii(header, raw, counts, n)
        cols = np.split(table, np.cumsum(counts)[:-1], axis=1)
        fields = {nm: c.astype(dt) for nm, c, dt in zip(names, cols, dtypes, strict=True)}
    elif kind == "binary":
        rec = np.dtype([(nm, dt, (c,)) for nm, dt, c in zip(names, dtypes, counts, strict=True)])
        held = max(0, len(raw) - pos) // rec.itemsize
        if held < n:
            raise CloudFormatError(path, f"the binary data ends after {held} of the {n} points")
        arr = np.frombuffer(raw, dtype=rec, count=n, offset=pos)
        fields = {nm: arr[nm] for nm in names}
    elif kind == "binary_compressed":
        point_size = sum(d.itemsize * c for d, c in zip(dtypes, counts, strict=True))
        data = _pcd_decompressed(header, raw, n * point_size)
        fields, off = {}, 0
        for nm, dt, c in zip(names, dtypes, counts, strict=True):
            fields[nm] = np.frombuffer(data, dtype=dt, count=n * c, offset=off).reshape(n, c)
            off += n * c * dt.itemsize
    else:
        raise header.error("DATA", f"unknown PCD DATA kind {kind!r}")
    fields = {nm: (a[:, 0] if a.ndim == 2 and a.shape[1] == 1 else a) for nm, a in fields.items()}
    return fields, header.values


def _pcd_decompressed(header: PcdHeader, raw: bytes, size: int) -> bytes:
    """The LZF block of a ``binary_compressed`` PCD, checked against the header."""
    pos = header.offset
    if len(raw) < pos + 8:
        raise CloudFormatError(header.path, "the compressed data has no size words")
    csize, usize = (int(v) for v in np.frombuffer(raw, dtype="<u4", count=2, offset=pos))
    if usize != size:
        problem = f"the compressed data unpacks to {usize} bytes, the fields need {size}"
        raise CloudFormatError(header.path, problem)
    if len(raw) < pos + 8 + csize:
        problem = f"the compressed data is cut short: {len(raw) - pos - 8} of {csize} bytes"
        raise CloudFormatError(header.path, problem)
    try:
        return lzf_decompress(raw[pos + 8 : pos + 8 + csize], usize)
    except (ValueError, IndexError) as exc:
        raise CloudFormatError(header.path, f"corrupt compressed data ({exc})") from None


_XYZ_SUFFIXES = (".xyz", ".xyzn", ".xyzrgb")
CLOUD_SUFFIXES = (".pcd", ".ply", *_XYZ_SUFFIXES)
"""The file suffixes :func:`read_cloud` reads."""


def read_cloud(path: str | Path, *, drop_invalid: bool = True, label_field: str = "label") -> Cloud:
    """Read PCD (own parser), PLY or XYZ (Open3D), keeping ``label_field`` (a PCD
    field or PLY vertex property) as the labels, with the
    file's normals if every point has one (``None`` otherwise, and they are
    estimated). Points with a non-finite coordinate are dropped unless
    ``drop_invalid`` is off.  A malformed file, an unknown suffix or a cloud without
    points raises :class:`CloudFormatError` naming the file (and the line)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".pcd":
        cloud = _read_pcd(path, label_field)
    elif suffix == ".ply" or suffix in _XYZ_SUFFIXES:
        cloud = _read_open3d(path, suffix)
        if suffix == ".ply":
            cloud.labels = _ply_vertex_property(path, label_field)
    else:
        known = "PCD, PLY or XYZ (.pcd, .ply, .xyz, .xyzn, .xyzrgb)"
        raise CloudFormatError(path, f"unknown point-cloud suffix {suffix!r}; expected {known}")
    if len(cloud) == 0:
        raise CloudFormatError(path, "the file holds no points")
    if drop_invalid:
        cloud = cloud.subset(np.isfinite(cloud.points).all(axis=1))
        if len(cloud) == 0:
            raise CloudFormatError(path, "no point has finite coordinates")
    n = cloud.normals
    if n is not None and not (np.isfinite(n).all() and np.linalg.norm(n, axis=1).min() > 0):
        cloud.normals = None  # some points lack a normal: estimate them all instead
    return cloud


def _read_pcd(path: Path, label_field: str) -> Cloud:
    fields, header = read_pcd_fields(path)
    missing = [c for c in "xyz" if c not in fields]
    if missing:
        raise CloudFormatError(path, f"no {', '.join(missing)} field (FIELDS {' '.join(fields)})")
    pts = np.stack([fields[c] for c in "xyz"], axis=1).astype(np.float64)
    labels = fields[label_field].astype(np.int64) if label_field in fields else None
    width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
    names = ("normal_x", "normal_y", "normal_z")
    normals = (
        np.stack([fields[c] for c in names], axis=1).astype(np.float64)
        if all(c in fields for c in names)
        else None
    )
    return Cloud(pts, labels, np.arange(len(pts)), (height, width), normals=normals)


def _read_open3d(path: Path, suffix: str) -> Cloud:
    """PLY or XYZ through Open3D, after :mod:`perception.io_checks` has checked the file."""
    import open3d as o3d

    declared = None
    if suffix == ".ply":
        declared = check_ply(path)
    else:
        check_xyz(path)
    pcd = o3d.io.read_point_cloud(str(path))
    pts = np.asarray(pcd.points, dtype=np.float64)
    if declared is not None:
        check_count(path, len(pts), declared)
    normals = np.asarray(pcd.normals, dtype=np.float64) if pcd.has_normals() else None
    return Cloud(pts, None, np.arange(len(pts)), (1, len(pts)), normals=normals)


def _ply_vertex_property(path: Path, name: str) -> np.ndarray | None:
    """The vertices' scalar property ``name`` (as integers) of a PLY file that
    :func:`perception.io_checks.check_ply` has accepted; None when the vertices have
    no such property, or when a list property before it makes binary records vary
    in size."""
    raw = path.read_bytes()
    fmt, elements, offset, _ = ply_header(path, raw)
    vertex = next(e for e in elements if e.name == "vertex")
    if vertex.properties.get(name) is None:
        return None
    before = elements[: elements.index(vertex)]
    if fmt == "ascii":
        body = raw[offset:].split(b"\n")[sum(e.count for e in before) :]
        rows = [line.split() for line in body if line.strip()][: vertex.count]
        column = list(vertex.properties).index(name)
        return np.array([float(r[column]) for r in rows]).astype(np.int64)
    sizes = [e.record_size() for e in before]
    if vertex.record_size() is None or None in sizes:
        return None
    order = "<" if fmt == "binary_little_endian" else ">"
    dtype = np.dtype([(p, order + t) for p, t in vertex.properties.items()])  # type: ignore[operator]
    start = offset + sum(e.count * n for e, n in zip(before, sizes, strict=True))
    return np.frombuffer(raw, dtype, vertex.count, start)[name].astype(np.int64)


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
