"""JSON helpers shared by the seewhy JSON and AIF JSON formats.

Documents are decoded with the fast C decoder.  Only when a value turns out to
be wrong is the text decoded a second time with a position-recording decoder
(:class:`JsonLocator`), to turn the value's path into a line number.
"""

from __future__ import annotations

import json
import json.decoder
import json.scanner
from collections.abc import Callable
from typing import Any

from kb.formats._common import (
    DocumentBuilder,
    FormatError,
    line_of,
    require_content,
    text_problem,
)

JsonPath = tuple[str | int, ...]


def load(text: str, source: str) -> Any:
    """Decode JSON text; syntax errors become :class:`FormatError` at their line."""
    require_content(text, source)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise FormatError(f"invalid JSON: {exc.msg}", source, exc.lineno) from None
    except RecursionError:
        raise FormatError("JSON nested too deeply", source) from None


class _Dict(dict):
    pos = 0


class _List(list):
    pos = 0


def _decode_with_positions(text: str) -> Any:
    """Decode ``text`` into dict/list subclasses that remember their start offset."""

    def parse_object(s_and_end: tuple[str, int], *args: Any) -> tuple[_Dict, int]:
        obj, end = json.decoder.JSONObject(s_and_end, *args)
        located = _Dict(obj)
        located.pos = s_and_end[1] - 1
        return located, end

    def parse_array(s_and_end: tuple[str, int], scan_once: Any) -> tuple[_List, int]:
        arr, end = json.decoder.JSONArray(s_and_end, scan_once)
        located = _List(arr)
        located.pos = s_and_end[1] - 1
        return located, end

    decoder = json.JSONDecoder()
    decoder.parse_object = parse_object  # type: ignore[attr-defined]
    decoder.parse_array = parse_array  # type: ignore[attr-defined]
    decoder.scan_once = json.scanner.py_make_scanner(decoder)  # type: ignore[attr-defined]
    return decoder.decode(text)


class JsonLocator:
    """Maps a path into a decoded JSON text to the line where it starts.

    The line is that of the innermost object or array on the path (a scalar is
    reported at the line of the object holding it).
    """

    def __init__(self, text: str) -> None:
        self.text = text

    def __call__(self, path: JsonPath) -> int:
        try:
            node = _decode_with_positions(self.text)
        except RecursionError:
            return 0
        pos = node.pos if isinstance(node, _Dict | _List) else 0
        for key in path:
            try:
                node = node[key]
            except (KeyError, IndexError, TypeError):
                break
            if isinstance(node, _Dict | _List):
                pos = node.pos
        return line_of(self.text, pos)


def builder(text: str, source: str, name: str) -> DocumentBuilder:
    """A :class:`DocumentBuilder` whose locations are JSON paths into ``text``."""
    return DocumentBuilder(source, name, locate=JsonLocator(text))


def string_problem(value: object) -> str | None:
    """Why ``value`` is not a (storable) string, or None."""
    if not isinstance(value, str):
        return f"expected a string, not {value!r}"
    return text_problem(value, "string")


def expect_object(b: DocumentBuilder, value: Any, path: JsonPath, what: str) -> dict:
    """``value`` if it is a JSON object, else raise at ``path``."""
    if not isinstance(value, dict):
        raise b.fail(f"{what} must be a JSON object, not {type(value).__name__}", path)
    return value


def field(
    b: DocumentBuilder,
    obj: dict,
    path: JsonPath,
    key: str,
    problem: Callable[[Any], str | None],
    *,
    required: bool = False,
) -> Any:
    """``obj[key]`` checked by ``problem``; None when absent or null (an error if required)."""
    value = obj.get(key)
    if value is None:
        if required:
            raise b.fail(f"missing {key!r}", path)
        return None
    b.check(problem(value), (*path, key))
    return value


def array(
    b: DocumentBuilder, obj: dict, path: JsonPath, key: str, *, required: bool = False
) -> list:
    """``obj[key]`` as a list (absent: empty, or an error if required)."""
    if required and key not in obj:
        raise b.fail(f"missing {key!r}", path)
    value = obj.get(key, [])
    if not isinstance(value, list):
        raise b.fail(f"{key!r} must be a JSON array", (*path, key))
    return value


_ENCODER = json.JSONEncoder(ensure_ascii=False, allow_nan=False)


def dumps_rows(document: dict[str, Any]) -> str:
    """``document`` as JSON with each element of its top-level lists on a line of its own."""

    dump = _ENCODER.encode
    members = []
    for key, value in document.items():
        if isinstance(value, list) and value:
            rows = ",\n".join(f"  {dump(row)}" for row in value)
            members.append(f"{dump(key)}: [\n{rows}\n ]")
        else:
            members.append(f"{dump(key)}: {dump(value)}")
    return "{" + ",\n ".join(members) + "}\n"
