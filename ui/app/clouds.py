"""The point cloud an expert gives a page: a path or an uploaded file, read with
:func:`perception.features.read_view` (the file's own normals kept, too-small
clouds refused), or ``None`` after the page shows why it cannot be read."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import streamlit as st

from perception.features import read_view
from perception.io_checks import CloudFormatError
from perception.render import Drawn, render_segmentations

SUFFIXES = ("pcd", "ply", "xyz")


@dataclass(frozen=True)
class Cloud:
    """The points of the chosen cloud, its file name and default object id, and
    the file's normals and per-point labels if it has them."""

    points: np.ndarray
    name: str
    stem: str
    normals: np.ndarray | None = None
    labels: np.ndarray | None = None


def cloud_inputs(prefix: str):
    """Draw the cloud chooser (keys ``<prefix>_origin``, ``_path``, ``_upload``) and
    return what was chosen: ``(path text, None)`` or ``("", uploaded file or None)``."""
    origin = st.radio("Cloud", ("Path", "Upload"), horizontal=True, key=f"{prefix}_origin")
    if origin == "Path":
        return st.text_input("Cloud file (PCD, PLY, XYZ)", key=f"{prefix}_path").strip(), None
    return "", st.file_uploader("Cloud file", type=list(SUFFIXES), key=f"{prefix}_upload")


def read_chosen(path: str, upload) -> Cloud | None:
    """The cloud of :func:`cloud_inputs`'s answer, or ``None`` after saying why not."""
    if not path and upload is None:
        st.warning("Give a cloud file first.", icon=":material/info:")
        return None
    return read_path(path) if upload is None else read_upload(upload)


def _read(path: Path, name: str) -> Cloud | None:
    try:
        read = read_view(path)
    except CloudFormatError as exc:  # named by the file the expert gave, not a temporary copy
        st.error(
            f"Cannot read the cloud `{exc.located(name)}`: {exc.problem}",
            icon=":material/broken_image:",
        )
        return None
    except OSError as exc:
        st.error(f"Cannot read the cloud `{name}`: {exc}", icon=":material/broken_image:")
        return None
    return Cloud(read.points, Path(name).name, Path(name).stem, read.normals, read.labels)


def typed_path(text: str) -> Path:
    """The path an expert typed, ``~`` expanded where it can be (``~nobody/…`` of a
    user this machine does not have stays as typed, and is then not found)."""
    path = Path(text.strip())
    try:
        return path.expanduser()
    except RuntimeError:
        return path


def read_path(text: str) -> Cloud | None:
    """The cloud at ``text``, or ``None`` after showing why it cannot be read."""
    path = typed_path(text)
    if not path.is_file():
        problem = "is a directory, not a cloud file" if path.is_dir() else "not found"
        st.error(f"Cloud file `{path}` {problem}.", icon=":material/broken_image:")
        return None
    return _read(path, str(path))


def read_upload(upload) -> Cloud | None:
    """The uploaded cloud (written to a temporary file with its suffix, for
    :func:`perception.features.read_view`), or ``None`` after showing why not."""
    suffix = Path(upload.name).suffix.lower()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"cloud{suffix}"
        path.write_bytes(upload.getvalue())
        return _read(path, upload.name)


def png(drawn: Drawn) -> bytes:
    """``drawn`` as PNG bytes (:func:`perception.render.render_segmentations`)."""
    with tempfile.TemporaryDirectory() as tmp:
        return render_segmentations([drawn], Path(tmp) / "p.png").read_bytes()
