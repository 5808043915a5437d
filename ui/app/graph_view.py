"""Drawing frameworks: a precomputed layout and Cytoscape elements for the Graph page,
and Graphviz DOT for the small explanation graphs of the Why page.

The layout is computed once per revision in Python (networkx's spring layout,
which uses scipy's sparse solver from 500 nodes up) and handed to Cytoscape as
a ``preset`` layout with animation off, so the browser never runs physics and
1,000 arguments with 3,000 relations stay responsive.  For larger frameworks
the page draws the neighbourhood of one argument (:func:`focus_nodes`).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Mapping
from typing import Any

import networkx as nx
from st_link_analysis import EdgeStyle, NodeStyle

from kb.formats.document import ArgumentRecord
from reasoning import AF, BAF
from reasoning.explanation import Explanation, Node
from ui.app.status import STATUS_COLOURS

ATTACK_COLOUR = "#c62828"
SUPPORT_COLOUR = "#2e7d32"
PRESET_LAYOUT = {"name": "preset", "fit": True, "padding": 20, "animate": False}
MAX_DOT_NODES = 80
FULL_VIEW_LIMIT = 2_000
"""Above this many arguments the Graph page draws only the focus view."""


def _relations(fw: AF) -> Iterable[tuple[str, str, str]]:
    yield from (("attack", a, b) for a, b in sorted(fw.attacks))
    if isinstance(fw, BAF):
        yield from (("support", a, b) for a, b in sorted(fw.supports))


def _undirected(fw: AF) -> nx.Graph:
    g = nx.Graph()
    g.add_nodes_from(fw.names)
    g.add_edges_from((a, b) for _, a, b in _relations(fw))
    return g


def focus_nodes(fw: AF, centre: str, radius: int) -> set[str]:
    """The arguments within ``radius`` attack / support steps of ``centre``."""
    return set(nx.ego_graph(_undirected(fw), centre, radius=radius))


Positions = dict[str, tuple[float, float]]
REUSE_FRACTION = 0.8
"""Reuse an earlier layout when it already places this share of the nodes."""


def layout(
    fw: AF, nodes: Collection[str] | None = None, previous: Mapping[str, tuple] | None = None
) -> Positions:
    """Pixel positions for ``nodes`` (default: every argument).

    With ``previous`` positions (of an earlier revision) covering most nodes, those
    stay where they were and each new node goes to the centre of its placed
    neighbours (or beside the drawing when it has none), so an edit does not move
    the picture and costs no new layout.  Otherwise: networkx's seeded spring
    layout (Fruchterman & Reingold 1991).
    """
    g = _undirected(fw)
    if nodes is not None:
        g = g.subgraph(nodes)
    if not g:
        return {}
    kept = {n: previous[n] for n in g if n in previous} if previous else {}
    if len(kept) >= REUSE_FRACTION * len(g):
        return _extend(g, kept)
    scale = max(150.0, 80.0 * math.sqrt(len(g)))
    pos = nx.spring_layout(g, seed=0, scale=scale)
    return {n: (float(x), float(y)) for n, (x, y) in pos.items()}


def _extend(g: nx.Graph, kept: Mapping[str, tuple[float, float]]) -> Positions:
    """``kept`` plus a position for every other node of ``g`` (see :func:`layout`)."""
    pos = dict(kept)
    xs = [x for x, _ in kept.values()]
    ys = [y for _, y in kept.values()]
    right, top, step = max(xs), min(ys), 60.0
    for i, n in enumerate(sorted(set(g) - set(kept))):
        placed = [pos[m] for m in g[n] if m in pos]
        if placed:
            x = sum(p[0] for p in placed) / len(placed) + step / 2
            y = sum(p[1] for p in placed) / len(placed) + step / 2
        else:
            x, y = right + step, top + i * step
        pos[n] = (x, y)
    return pos


def matches(record: ArgumentRecord, sources: Collection[str], text: str) -> bool:
    """Whether an argument passes the Graph page's source and label-text filters."""
    needle = text.strip().lower()
    haystack = f"{record.name} {record.label or ''}".lower()
    return record.source in sources and needle in haystack


def rule_text(record: ArgumentRecord) -> str | None:
    """``premises → conclusion`` of a structured (learner) argument, else ``None``."""
    if not record.conclusion:
        return None
    return f"{', '.join(record.premises) or '⊤'} → {record.conclusion}"


def _node_data(record: ArgumentRecord, status: str) -> dict[str, str]:
    """What the graph shows about an argument (its info panel lists these fields)."""
    data = {"id": record.name, "label": status, "name": record.display, "source": record.source}
    rule = rule_text(record)
    if rule:
        data["rule"] = rule
    return data


def elements(
    fw: AF,
    positions: Mapping[str, tuple[float, float]],
    status: Mapping[str, str],
    records: Mapping[str, ArgumentRecord],
    visible: Collection[str],
) -> dict[str, list[dict[str, Any]]]:
    """Cytoscape elements for the ``visible`` arguments that have a position, with the
    attacks and supports among them; a node's ``label`` is its status (for styling)."""
    shown = {n for n in visible if n in positions}
    nodes = [
        {
            "data": _node_data(records[n], status[n]),
            "position": {"x": positions[n][0], "y": positions[n][1]},
        }
        for n in fw.names
        if n in shown
    ]
    edges = [
        {"data": {"id": f"{kind}:{a}->{b}", "source": a, "target": b, "label": kind}}
        for kind, a, b in _relations(fw)
        if a in shown and b in shown
    ]
    return {"nodes": nodes, "edges": edges}


class DashedEdgeStyle(EdgeStyle):
    """An :class:`EdgeStyle` drawn as a dashed line (supports, unlike attacks)."""

    def dump(self) -> dict[str, Any]:
        out = super().dump()
        out["style"]["line-style"] = "dashed"
        return out


def node_styles() -> list[NodeStyle]:
    """One colour per status, captioned with the argument's label."""
    return [NodeStyle(s, colour, caption="name") for s, colour in STATUS_COLOURS.items()]


def edge_styles() -> list[EdgeStyle]:
    """Attacks solid red, supports dashed green, both with arrows."""
    # labeled=None: st-link-analysis 0.4 warns about its deprecated flag for any non-None value
    return [
        EdgeStyle("attack", ATTACK_COLOUR, labeled=None, directed=True),
        DashedEdgeStyle("support", SUPPORT_COLOUR, labeled=None, directed=True),
    ]


# -- explanation graphs (Graphviz DOT) ---------------------------------------------------


def _q(text: str) -> str:
    """``text`` as a DOT string (line breaks become DOT's ``\\n``)."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _dot(lines: list[str]) -> str:
    node = '  node [shape=box, style="rounded,filled", fontname=Helvetica];'
    return "\n".join(["digraph why {", "  rankdir=TB;", node, *lines, "}"])


def _dispute_tree(tree: dict[str, Any]) -> list[str]:
    """Dispute tree: proponent (green) ← opponent (red) ← proponent's defeater …"""
    lines: list[str] = []

    def visit(node: dict[str, Any]) -> str:
        me = f"n{len(lines)}"
        mark = " (see above)" if node.get("see_above") else ""
        label = f"P: {node['proponent']}\nround {node['round']}{mark}"
        lines.append(f'  {me} [label={_q(label)}, fillcolor="#c8e6c9"];')
        for attack in node.get("attacks", ()):
            if len(lines) >= MAX_DOT_NODES:
                break
            opp = f"n{len(lines)}"
            lines.append(f'  {opp} [label={_q("O: " + attack["opponent"])}, fillcolor="#ffcdd2"];')
            lines.append(f'  {opp} -> {me} [label=attacks, color="{ATTACK_COLOUR}"];')
            child = visit(attack["defeated_by"])
            lines.append(f'  {child} -> {opp} [label=defeats, color="{SUPPORT_COLOUR}"];')
        return me

    visit(tree)
    return lines


def _refutation(root: Node) -> list[str]:
    """Refutation tree: each set with its conflict or pivot, one child per branch."""
    lines: list[str] = []

    def visit(node: Node) -> str:
        me = f"n{len(lines)}"
        members = "{" + ", ".join(node["set"]) + "}"
        if "conflict" in node:
            x, y = node["conflict"]
            text, fill = f"{members}\nconflict: {x} attacks {y}", "#ffcdd2"
        else:
            what = "attacks the set" if node["rule"] == "defend" else "must be in or attacked"
            text, fill = f"{members}\n{node['pivot']} {what}", "#fff9c4"
        lines.append(f'  {me} [label={_q(text)}, fillcolor="{fill}"];')
        for branch, child in node.get("branches", {}).items():
            if len(lines) >= MAX_DOT_NODES:
                break
            lines.append(f"  {me} -> {visit(child)} [label={_q('+ ' + branch)}];")
        return me

    visit(root)
    return lines


def _neighbourhood(fw: AF, argument: str, members: frozenset[str]) -> list[str]:
    """The argument, the witness members and their attackers, with the attacks among them."""
    attackers = {a: set(fw.attackers(a)) for a in members | {argument}}
    nodes = sorted(members | {argument} | set().union(*attackers.values()))[:MAX_DOT_NODES]
    shown = set(nodes)
    lines = []
    for n in nodes:
        fill = "#c8e6c9" if n in members else "#ffcdd2"
        width = 3 if n == argument else 1
        lines.append(f'  {_q(n)} [fillcolor="{fill}", penwidth={width}];')
    for kind, a, b in _relations(fw):
        if a in shown and b in shown:
            colour = ATTACK_COLOUR if kind == "attack" else SUPPORT_COLOUR
            style = "solid" if kind == "attack" else "dashed"
            lines.append(f'  {_q(a)} -> {_q(b)} [color="{colour}", style={style}];')
    return lines


def explanation_dot(explanation: Explanation, fw: AF) -> str:
    """A small Graphviz graph of ``explanation``: its dispute tree, its refutation tree,
    or the neighbourhood of its witness (members green, the rest red)."""
    if explanation.kind == "strongly-admissible":
        return _dot(_dispute_tree(explanation.to_dict()["tree"]))
    if explanation.refutation is not None:
        return _dot(_refutation(explanation.refutation))
    members = explanation.witness or frozenset().union(*explanation.extensions)
    return _dot(_neighbourhood(fw, explanation.argument, frozenset(members)))
