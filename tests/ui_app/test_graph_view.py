"""Drawing helpers of the app (:mod:`ui.app.graph_view`) on real frameworks and real
explanations."""

from __future__ import annotations

from kb.formats.document import ArgumentRecord
from reasoning import AF, BAF, explain
from ui.app import graph_view


def test_layout_places_every_node_and_is_deterministic() -> None:
    af = AF(["a", "b", "c"], [("a", "b"), ("b", "c")])
    pos = graph_view.layout(af)
    assert set(pos) == {"a", "b", "c"} and pos == graph_view.layout(af)


def test_layout_reuses_earlier_positions_and_places_new_nodes_near_neighbours() -> None:
    names = [f"n{i}" for i in range(10)]
    before = AF(names, [(names[i], names[i + 1]) for i in range(9)])
    previous = graph_view.layout(before)
    after = AF([*names, "new"], [*before.attacks, ("new", "n0")])
    pos = graph_view.layout(after, previous=previous)
    assert {n: pos[n] for n in names} == previous
    assert pos["new"] == (previous["n0"][0] + 30.0, previous["n0"][1] + 30.0)


def test_focus_nodes_follow_attacks_and_supports_both_ways() -> None:
    baf = BAF(["a", "b", "c", "d"], [("a", "b")], [("c", "b")])
    assert graph_view.focus_nodes(baf, "b", 1) == {"a", "b", "c"}
    assert graph_view.focus_nodes(baf, "d", 3) == {"d"}


def test_elements_keep_visible_nodes_and_the_relations_among_them() -> None:
    baf = BAF(["a", "b", "c"], [("a", "b")], [("c", "b")])
    records = {
        "a": ArgumentRecord("a", label="A!", source="expert"),
        "b": ArgumentRecord("b", source="learner", premises=("x",), conclusion="y"),
        "c": ArgumentRecord("c", source="perception"),
    }
    status = {"a": "in", "b": "out", "c": "in"}
    positions = graph_view.layout(baf)
    visible = [n for n, r in records.items() if graph_view.matches(r, ("expert", "learner"), "")]
    els = graph_view.elements(baf, positions, status, records, visible)
    assert [n["data"] for n in els["nodes"]] == [
        {"id": "a", "label": "in", "name": "A!", "source": "expert"},
        {"id": "b", "label": "out", "name": "b", "source": "learner", "rule": "x → y"},
    ]
    assert [e["data"]["id"] for e in els["edges"]] == ["attack:a->b"]
    all_three = graph_view.elements(baf, positions, status, records, records)
    assert [e["data"]["label"] for e in all_three["edges"]] == ["attack", "support"]


def test_label_filter_is_case_insensitive_on_name_and_label() -> None:
    record = ArgumentRecord("cup1", label="Handle Seen", source="perception")
    assert graph_view.matches(record, ("perception",), "handle")
    assert graph_view.matches(record, ("perception",), "CUP")
    assert not graph_view.matches(record, ("expert",), "cup")


def test_explanation_graphs() -> None:
    af = AF(["a", "b", "c", "d", "e"], [("a", "b"), ("b", "c"), ("d", "e"), ("e", "d")])
    tree = graph_view.explanation_dot(explain(af, "c", "GR"), af)
    assert "P: c\\nround 2" in tree and "O: b" in tree and "defeats" in tree
    refuted = graph_view.explanation_dot(explain(af, "b", "PR"), af)
    assert "{b}\\na attacks the set" in refuted
    witness = graph_view.explanation_dot(explain(af, "d", "PR"), af)
    assert '"e" -> "d"' in witness and '"d" [fillcolor="#c8e6c9", penwidth=3]' in witness
    quoted = AF(['say "hi"', "x"], [("x", 'say "hi"')])
    dot = graph_view.explanation_dot(explain(quoted, 'say "hi"'), quoted)
    assert '"x" -> "say \\"hi\\""' in dot
