"""Round trips, malformed input and fuzzing for every interchange format (kb.formats)."""

from __future__ import annotations

import contextlib
import io
import re

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from kb import formats
from kb.formats import FormatError, iccma
from kb.formats.document import SOURCES, ArgumentRecord, Document, RelationRecord
from reasoning.framework import AF, BAF

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
READABLE = [name for name, f in formats.FORMATS.items() if f.can_read]

# -- strategies ---------------------------------------------------------------------------------

ANY_TEXT = st.characters(exclude_categories=("Cs",))  # anything storable as UTF-8
XML_TEXT = st.characters(exclude_categories=("Cs", "Cc", "Cn"), include_characters="\t\n\r")
WORD = st.characters(exclude_categories=("Cs", "Cc", "Zs", "Zl", "Zp"))
TRICKY = st.sampled_from(["a", "arg", "x y", 'q"uote', "back\\slash", "new\nline", "é", "1", "#"])


def names(alphabet: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(TRICKY, st.text(alphabet, min_size=1, max_size=6))


@st.composite
def documents(
    draw: st.DrawFn,
    name_strategy: st.SearchStrategy[str],
    *,
    text: st.SearchStrategy[str] | None = None,
    supports: bool = True,
    full: bool = False,
) -> Document:
    """A random consistent document; ``full`` fills every record field."""
    arg_names = draw(st.lists(name_strategy, unique=True, max_size=7))
    optional = st.none() | st.text(text, max_size=5) if text is not None else st.none()
    weight = st.none() | st.floats(allow_nan=False, allow_infinity=False) if full else st.none()
    arguments = [
        ArgumentRecord(
            a,
            label=draw(optional),
            premises=tuple(draw(st.lists(st.text(text, max_size=3), max_size=2))) if full else (),
            conclusion=draw(optional) if full else None,
            weight=draw(weight),
            kind=draw(optional) if full else None,
            source=draw(st.sampled_from(SOURCES)) if full else "import",
            actor=draw(optional) if full else None,
        )
        for a in arg_names
    ]
    relations: list[RelationRecord] = []
    if arg_names:
        kinds = st.sampled_from(["attack", "support"] if supports else ["attack"])
        ends = st.sampled_from(arg_names)
        triples = draw(st.lists(st.tuples(kinds, ends, ends), unique=True, max_size=12))
        relations = [
            RelationRecord(
                k,
                s,
                d,
                weight=draw(weight),
                provenance=draw(st.text(text, min_size=1, max_size=4)) if full else "import",
            )
            for k, s, d in triples
        ]
    doc_name = draw(st.text(text, min_size=1, max_size=5)) if full else "default"
    return Document(name=doc_name, arguments=arguments, relations=relations)


def skeleton(doc: Document) -> tuple[list[str], set[tuple[str, str, str]]]:
    """What every format keeps: argument names in order and the relation set."""
    return [a.name for a in doc.arguments], {(r.kind, r.src, r.dst) for r in doc.relations}


def labels(doc: Document, normalise=lambda label: label) -> list[str | None]:
    return [normalise(a.label) or None if a.label is not None else None for a in doc.arguments]


# -- round trips --------------------------------------------------------------------------------


@SETTINGS
@given(documents(names(ANY_TEXT), text=ANY_TEXT, full=True))
def test_json_round_trip_is_lossless(doc: Document) -> None:
    assert formats.parse(formats.write(doc, "json"), "json") == doc


@SETTINGS
@given(documents(names(XML_TEXT), text=XML_TEXT, full=True))
def test_graphml_round_trip_is_lossless(doc: Document) -> None:
    text = formats.write(doc, "graphml")
    assert formats.parse(text, "graphml") == doc
    graph = nx.read_graphml(io.BytesIO(text.encode()))  # another reader agrees on the graph
    assert set(graph.nodes) == {a.name for a in doc.arguments}
    assert graph.number_of_edges() == len(doc.relations)


@SETTINGS
@given(documents(names(ANY_TEXT), text=ANY_TEXT))
def test_apx_round_trip_keeps_names_and_relations(doc: Document) -> None:
    assert skeleton(formats.parse(formats.write(doc, "apx"), "apx")) == skeleton(doc)


@SETTINGS
@given(documents(names(WORD).filter(lambda n: n.split() == [n] and n != "#"), text=ANY_TEXT))
def test_tgf_round_trip_keeps_names_labels_and_relations(doc: Document) -> None:
    back = formats.parse(formats.write(doc, "tgf"), "tgf")
    assert skeleton(back) == skeleton(doc)
    assert labels(back) == labels(doc, lambda label: label.replace("\n", " ").strip())


@SETTINGS
@given(documents(names(ANY_TEXT), text=ANY_TEXT))
def test_aif_round_trip_keeps_names_labels_and_relations(doc: Document) -> None:
    back = formats.parse(formats.write(doc, "aif"), "aif")
    assert skeleton(back) == skeleton(doc)
    expected = [None if a.label == a.name else a.label for a in doc.arguments]
    assert [a.label for a in back.arguments] == expected


@SETTINGS
@given(documents(names(ANY_TEXT), supports=False))
def test_iccma_round_trip_keeps_names_through_name_comments(doc: Document) -> None:
    text = formats.write(doc, "i23")
    assert formats.parse(text, "i23") == doc
    assert iccma.parse_framework_fast(text) == doc.to_framework()


@SETTINGS
@given(documents(st.sampled_from([str(i) for i in range(1, 9)]), supports=False))
def test_iccma_numeric_names_in_order_need_no_name_comments(doc: Document) -> None:
    text = formats.write(doc, "i23")
    in_order = [a.name for a in doc.arguments] == [str(i) for i in range(1, len(doc.arguments) + 1)]
    assert ("#name" not in text) == in_order


@SETTINGS
@given(documents(names(ANY_TEXT)))
def test_dot_output_is_well_formed(doc: Document) -> None:
    text = formats.write(doc, "dot")
    quoted = r'"((?:[^"\\]|\\.)*)"'
    unquote = lambda s: re.sub(r"\\(.)", lambda m: "\n" if m[1] == "n" else m[1], s)  # noqa: E731
    lines = text.split("\n")[:-1]  # only \n ends a line; names may hold \r, \u2028 …
    assert re.fullmatch(rf"digraph {quoted} {{", lines[0]) and lines[-1] == "}"
    nodes, edges = [], set()
    for line in lines[1:-1]:
        node = re.fullmatch(rf"  {quoted} \[label={quoted}\];", line)
        edge = re.fullmatch(rf"  {quoted} -> {quoted} \[style=(solid|dashed), .*\];", line)
        assert node or edge, line
        if node:
            nodes.append(unquote(node[1]))
        else:
            kind = "attack" if edge[3] == "solid" else "support"
            edges.add((kind, unquote(edge[1]), unquote(edge[2])))
    assert (nodes, edges) == skeleton(doc)


def test_iccma_plain_file_and_duplicates() -> None:
    doc = formats.parse("p af 3\n# hello\n1 2\n\n2 3\n1 2\r\n3 3\n", "i23")
    assert [a.name for a in doc.arguments] == ["1", "2", "3"]
    assert doc.attacks == [("1", "2"), ("2", "3"), ("3", "3")]  # duplicate collapsed, order kept


def test_apx_statements_in_any_order_with_comments() -> None:
    doc = formats.parse('att(a, "b c"). % x\narg(a). arg(a).\narg(\n "b c" ) .support(a,a).', "apx")
    assert skeleton(doc) == (["a", "b c"], {("attack", "a", "b c"), ("support", "a", "a")})


def test_aif_reads_aifdb_style_nodes_and_skips_dialogue_layer() -> None:
    text = """{"nodes": [
      {"nodeID": 1, "text": "rain", "type": "I"}, {"nodeID": "2", "text": "wet", "type": "I"},
      {"nodeID": "3", "text": "Default Inference", "type": "RA"},
      {"nodeID": "4", "text": "Default Conflict", "type": "CA"},
      {"nodeID": "5", "text": "Bob: it rains", "type": "L"},
      {"nodeID": "6", "text": "Asserting", "type": "YA"}],
     "edges": [{"fromID": 1, "toID": "3"}, {"fromID": "3", "toID": "2"},
      {"fromID": "2", "toID": "4"}, {"fromID": "4", "toID": "3"},
      {"fromID": "5", "toID": "6"}, {"fromID": "6", "toID": "1"}], "locutions": []}"""
    doc = formats.parse(text, "aif")
    assert skeleton(doc) == (["1", "2"], {("support", "1", "2")})  # the undercut 4 -> 3 is skipped
    assert [a.label for a in doc.arguments] == ["rain", "wet"]


# -- files, registry, errors --------------------------------------------------------------------


def test_registry_and_detection(tmp_path) -> None:
    assert {f.name for f in formats.FORMATS.values() if not f.can_read} == {"dot"}
    assert all(f.can_write for f in formats.FORMATS.values())
    cases = {
        "a.af": "i23",
        "a.I23": "i23",
        "a.apx": "apx",
        "a.tgf": "tgf",
        "a.json": "json",
        "a.aif.json": "aif",
        "a.aif": "aif",
        "a.graphml": "graphml",
        "a.dot": "dot",
    }
    assert {p: formats.detect_format(p) for p in cases} == cases
    with pytest.raises(FormatError, match="cannot tell the format"):
        formats.detect_format("a.txt")
    with pytest.raises(FormatError, match="choose one of i23, apx, tgf, json, aif, graphml$"):
        formats.detect_format("a.txt", "read")  # not dot, which cannot be read
    with pytest.raises(FormatError, match="choose one of .*graphml, dot$"):
        formats.detect_format("a.txt", "write")
    with pytest.raises(FormatError, match="cannot be read"):
        formats.parse("", "dot")


def test_a_file_that_cannot_be_read_is_named_in_one_line(tmp_path) -> None:
    missing, folder = tmp_path / "x.apx", tmp_path / "adir.apx"
    folder.mkdir()
    with pytest.raises(FileNotFoundError) as caught:
        formats.read_document(missing)
    assert str(caught.value) == f"{missing}: no such file"
    with pytest.raises(IsADirectoryError) as caught:
        formats.read_framework(folder)
    assert str(caught.value) == f"{folder}: is a directory"


def test_aif_undercuts_are_still_skipped_not_refused() -> None:
    text = (
        '{"nodes": [{"nodeID": "a", "type": "I"}, {"nodeID": "b", "type": "I"},'
        ' {"nodeID": "x", "type": "I"}, {"nodeID": "r", "type": "RA"},'
        ' {"nodeID": "c", "type": "CA"}],'
        ' "edges": [{"fromID": "a", "toID": "r"}, {"fromID": "r", "toID": "b"},'
        ' {"fromID": "x", "toID": "c"}, {"fromID": "c", "toID": "r"}]}'
    )
    assert formats.parse(text, "aif").relations == [RelationRecord("support", "a", "b")]


def test_tgf_edges_labelled_attack_support_or_nothing() -> None:
    doc = formats.parse("a\nb\n#\na b attack\nb a support\nb b\n", "tgf")
    assert doc.attacks == [("a", "b"), ("b", "b")] and doc.supports == [("b", "a")]


def test_read_document_and_framework(tmp_path) -> None:
    path = tmp_path / "x.apx"
    path.write_text("arg(a). arg(b). att(a,b). support(b,a).\n")
    assert isinstance(formats.read_framework(path), BAF)
    assert formats.read_document(path).attacks == [("a", "b")]
    af_path = tmp_path / "x.af"
    af_path.write_text('p af 2\n#name 1 "a"\n1 2\n')
    assert AF.read(af_path) == AF(["a", "2"], [("a", "2")])
    bad = tmp_path / "bad.af"
    bad.write_bytes(b"p af 2\n1 2\n\xff\xfe\n")
    with pytest.raises(FormatError) as err:
        formats.read_framework(bad)
    assert str(err.value) == f"{bad}:3: not UTF-8 text (byte 0xff)"


def test_writers_reject_what_the_format_cannot_express() -> None:
    doc = Document(
        arguments=[ArgumentRecord("x y"), ArgumentRecord("b\x01")],
        relations=[RelationRecord("support", "x y", "x y")],
    )
    with pytest.raises(FormatError, match="cannot express supports"):
        formats.write(doc, "i23")
    with pytest.raises(FormatError, match="TGF cannot express the argument name 'x y'"):
        formats.write(doc, "tgf")
    with pytest.raises(FormatError, match="U\\+0001"):
        formats.write(doc, "graphml")
    dangling = Document(
        arguments=[ArgumentRecord("a")], relations=[RelationRecord("attack", "a", "z")]
    )
    with pytest.raises(FormatError, match="<apx writer>: attack names unknown argument 'z'"):
        formats.write(dangling, "apx")


GRAPHML_HEAD = '<graphml xmlns="http://graphml.graphdrawing.org/xmlns">\n'
JSON_HEAD = '{"format": "seewhy", "version": 1,\n'
BOMB = '<?xml version="1.0"?>\n<!DOCTYPE g [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>\n<graphml/>'

# (format, content, line, message fragment); line 0 = whole-file problem
MALFORMED = [
    ("i23", "", 0, "missing header"),
    ("i23", "# only a comment\n", 0, "missing header"),
    ("i23", "# c\np cnf 3\n1 2\n", 2, "bad header 'p cnf 3'"),
    ("i23", "p af 2\n1 3\n", 2, "argument index 3 out of range 1..2"),
    ("i23", "p af 2\n1 0\n", 2, "argument index 0 out of range"),
    ("i23", "p af 3\n1 2\n\n2 x\n", 4, "'x' is not a number"),
    ("i23", "p af 3\n1 2\n2 3 1\n", 3, "got 3 fields"),
    ("i23", "p af 3\n1 2\n2 3\n3", 4, "got 1 fields"),  # truncated mid-line
    ("i23", "p af 2\n1 2\n1 99999999999999999999\n", 3, "out of range"),
    ("i23", "p af 2\np af 2\n", 2, "'p' is not a number"),
    ("i23", 'p af 2\n#name 3 "c"\n', 2, "not in 1..2"),
    ("i23", 'p af 2\n#name 1 "a\n', 2, "malformed name comment"),
    ("i23", "p af 2\n1 2\n#name 1 plain\n", 3, "malformed name comment"),
    ("i23", "p af 2\n#name\n", 2, "malformed name comment"),
    ("i23", 'p af 2\n#name 1 "2"\n', 2, "name '2' given to arguments 1 and 2"),
    ("i23", 'p af 2\n#name 1 "a"\n#name 1 "b"\n', 3, "named twice"),
    ("apx", "arg(a).\natt(a,b).\n", 2, "attack names unknown argument 'b'"),
    ("apx", "arg(a).\narg(b", 2, "unexpected end of file"),
    ("apx", "arg(a).\natt(a,a)", 2, "unexpected end of file after ')'"),
    ("apx", 'arg(a).\narg("x).\n', 2, "unterminated string"),
    ("apx", "arg(a).\natt(a).\n", 2, "unknown statement att/1"),
    ("apx", "arg(a).\nfoo(a,a).\n", 2, "unknown statement foo/2"),
    ("apx", "arg(a). arg(b);\n", 1, "unexpected ';'"),
    ("apx", "\n\narg(a) arg(b).", 3, "expected '.' after ')', got 'arg'"),
    ("apx", 'arg("").', 1, "empty argument name"),
    ("apx", 'arg("\\q").', 1, "unknown escape"),
    ("tgf", "a\na\n", 2, "duplicate argument 'a'"),
    ("tgf", "a\n#\na b\n", 3, "attack names unknown argument 'b'"),
    ("tgf", "a x\nb\n#\na b\nb", 5, "expected an edge"),
    (
        "tgf",
        "a\nb\n#\na b support\na b frob\n",
        5,
        "unknown edge label 'frob' (an edge is labelled 'attack', 'support', or not at all",
    ),  # fmt: skip
    ("json", '{"format": "seewhy", "version": 1,\n"name": ""}', 1, "empty framework name"),
    (
        "json",
        '{"format": "seewhy", "version": 1, "name": 5}',
        1,
        "framework name must be a string, not int",
    ),  # fmt: skip
    ("json", "", 0, "empty file"),
    ("json", JSON_HEAD + ' "arguments": [{"name": "a"}', 2, "invalid JSON"),
    ("json", "[" * 100_000, 0, "nested too deeply"),
    ("json", '{"format": "seewhy", "version": 9}', 1, "unsupported seewhy JSON version 9"),
    ("json", '{"nodes": []}', 1, "looks like AIF"),
    ("json", JSON_HEAD + ' "arguments": [\n  {"name": "a"},\n  {"name": "a"}]}', 4, "duplicate"),
    ("json", JSON_HEAD + ' "arguments": [\n  {"name": 3}]}', 3, "must be a string"),
    ("json", JSON_HEAD + ' "arguments": [{"name": "a", "weight": NaN}]}', 2, "finite"),
    ("json", JSON_HEAD + ' "arguments": [{"name": "a", "source": "me"}]}', 2, "source must be"),
    (
        "json",
        JSON_HEAD + ' "arguments": [{"name": "a"}],\n "relations": [\n'
        '  {"kind": "attack", "src": "a", "dst": "a"},\n  {"kind": "attack", "src": "a",'
        ' "dst": "b"}]}',
        5,
        "attack names unknown argument 'b'",
    ),
    ("json", JSON_HEAD + ' "relations": [\n{"kind": "rebut", "src": "a", "dst": "a"}]}', 3, "kind"),
    ("aif", "", 0, "empty file"),
    ("aif", '{"edges": []}', 1, "missing 'nodes'"),
    ("aif", '{"nodes": [\n{"nodeID": "1", "type": "I"},\n{"nodeID": "1", "type": "I"}]}', 3, "dup"),
    (
        "aif",
        '{"nodes": [{"nodeID": "1", "type": "I"}],\n"edges": [\n{"fromID": "1", "toID": "9"}]}',
        3,
        "edge names unknown node '9'",
    ),
    ("aif", '{"nodes": [\n{"nodeID": true, "type": "I"}]}', 2, "must be a string"),
    (
        "aif",
        '{"nodes": [{"nodeID": "a", "type": "I"}, {"nodeID": "s", "type": "CA"}],\n"edges": [\n'
        '{"fromID": "a", "toID": "s"}]}',
        3,
        "conflict node 's' (CA) has no outgoing edge: the attack from 'a' has no target",
    ),
    (
        "aif",
        '{"nodes": [{"nodeID": "a", "type": "I"}, {"nodeID": "s", "type": "RA"}],\n"edges": [\n'
        '{"fromID": "s", "toID": "a"}]}',
        3,
        "inference node 's' (RA) has no incoming edge: the support on 'a' has no source",
    ),
    ("graphml", "", 0, "empty file"),
    ("graphml", GRAPHML_HEAD + '<graph id="g">\n<node id="a"/>', 3, "invalid XML: no element"),
    ("graphml", BOMB, 2, "DTD"),
    ("graphml", GRAPHML_HEAD + "<graph>&xxe;</graph></graphml>", 2, "undefined entity"),
    ("graphml", "<svg/>", 1, "not GraphML"),
    ("graphml", GRAPHML_HEAD + "</graphml>", 0, "no <graph>"),
    (
        "graphml",
        GRAPHML_HEAD + "<graph>\n<node id='a'/>\n<node id='a'/></graph></graphml>",
        4,
        "duplicate argument 'a'",
    ),
    (
        "graphml",
        GRAPHML_HEAD + "<graph>\n<node id='a'/>\n<edge source='a' target='b'/>\n</graph></graphml>",
        4,
        "attack names unknown argument 'b'",
    ),
    (
        "graphml",
        GRAPHML_HEAD + "<graph edgedefault='undirected'></graph></graphml>",
        2,
        "undirected",
    ),
    (
        "graphml",
        GRAPHML_HEAD + "<key id='w' for='edge' attr.name='weight'/><graph>\n<node id='a'/>"
        "<edge source='a' target='a'>\n<data key='w'>heavy</data></edge></graph></graphml>",
        4,
        "weight 'heavy' is not a number",
    ),
    (
        "graphml",
        GRAPHML_HEAD + "<graph><node id='a'>\n<data key='nope'/></node></graph></graphml>",
        3,
        "undeclared key",
    ),
]


@pytest.mark.parametrize(("fmt", "text", "line", "fragment"), MALFORMED)
def test_malformed_input_names_file_and_line(fmt: str, text: str, line: int, fragment: str) -> None:
    with pytest.raises(FormatError) as err:
        formats.parse(text, fmt, source="bad.file")
    assert (err.value.source, err.value.line) == ("bad.file", line), str(err.value)
    assert fragment in err.value.message
    prefix = f"bad.file:{line}: " if line else "bad.file: "
    assert str(err.value) == prefix + err.value.message


@pytest.mark.parametrize("fmt", READABLE)
@pytest.mark.parametrize(
    ("data", "line", "fragment"),
    [(b"GIF89a\n\x89\x00", 2, "not UTF-8"), (b"ok\nok\n\x00\x01", 3, "NUL")],
)
def test_binary_junk(fmt: str, data: bytes, line: int, fragment: str) -> None:
    with pytest.raises(FormatError) as err:
        formats.parse(data, fmt, source="junk")
    assert err.value.line == line and fragment in err.value.message


@pytest.mark.parametrize("fmt", ["apx", "tgf"])
def test_empty_apx_and_tgf_are_empty_frameworks(fmt: str) -> None:
    assert formats.parse("", fmt) == Document()


# -- fuzzing: nothing but FormatError ever escapes ----------------------------------------------

SAMPLE = Document(
    name="s",
    arguments=[ArgumentRecord("a", label="A", weight=0.5), ArgumentRecord("b c")],
    relations=[RelationRecord("attack", "a", "b c"), RelationRecord("support", "b c", "a", 2.0)],
)
SAMPLES = {
    fmt: formats.write(
        SAMPLE
        if fmt not in ("i23", "tgf")
        else Document(
            arguments=[ArgumentRecord("a"), ArgumentRecord("b")],
            relations=[RelationRecord("attack", "a", "b")],
        ),
        fmt,
    )
    for fmt in READABLE
}


def _parses_or_format_error(data: str | bytes, fmt: str) -> None:
    with contextlib.suppress(FormatError):
        formats.parse(data, fmt, source="fuzz")


@pytest.mark.parametrize("fmt", READABLE)
@settings(max_examples=60, deadline=None)
@given(data=st.binary(max_size=120))
def test_random_bytes_raise_only_format_error(fmt: str, data: bytes) -> None:
    _parses_or_format_error(data, fmt)


@pytest.mark.parametrize("fmt", READABLE)
@settings(max_examples=60, deadline=None)
@given(
    edits=st.lists(
        st.tuples(st.integers(0, 10_000), st.integers(0, 4), st.text(max_size=3)),
        min_size=1,
        max_size=4,
    )
)
def test_mutated_valid_files_raise_only_format_error(fmt: str, edits) -> None:
    text = SAMPLES[fmt]
    for pos, cut, insert in edits:
        pos %= len(text) + 1
        text = text[:pos] + insert + text[pos + cut :]
    _parses_or_format_error(text, fmt)


# -- the ICCMA fast path ------------------------------------------------------------------------


def test_iccma_fast_path_matches_document_path_on_a_large_file() -> None:
    rng = np.random.default_rng(7)
    n, m = 20_000, 60_000
    pairs = rng.integers(1, n + 1, size=(m, 2))
    body = "\n".join(f"{i} {j}" for i, j in pairs.tolist())
    text = f"p af {n}\n# generated\n{body}\n"
    fast = iccma.parse_framework_fast(text)
    assert fast == formats.parse(text, "i23").to_framework()
    assert len(fast) == n and fast.src.size == len({tuple(p) for p in pairs.tolist()})
    with pytest.raises(FormatError) as err:
        iccma.parse_framework_fast(text[:-1] + "9" * 30 + "\n", "big.af")
    assert err.value.line == m + 2
