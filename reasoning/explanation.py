"""Explanations of (non-)acceptance with checkable certificates, and their verifier.

:func:`explain` answers "why is ``a`` (not) accepted under ``semantics`` in
``mode``?" with an :class:`Explanation` whose ``kind`` names the certificate;
:func:`verify` checks a certificate against the framework from the
definitions alone and raises :class:`ExplanationError` when it does not hold.

Certificates (``R`` is the attack relation, ``W`` the witness set)
-----------------------------------------------------------------
``strongly-admissible`` — ``a`` is in the grounded extension (GR; also CO/PR/ST
    skeptically, the grounded extension being in every complete, preferred
    and stable extension).  ``W ∋ a`` is conflict-free and carries a numbering
    ``n: W → {1, 2, …}`` and, for each member ``x`` and each attacker ``y`` of
    ``x``, a defeater ``d ∈ W`` with ``d R y`` and ``n(d) < n(x)``: each
    defender is introduced before it is needed, so ``W`` is strongly admissible
    (Baroni & Giacomin 2007; Caminada 2014) by induction on ``n``.  ``n(x)`` is
    the round of the iteration ``F(∅), F²(∅), …`` of the characteristic
    function (thesis §2.2.1) at which ``x`` enters; ``W`` is the part of the
    grounded extension that ``a``'s defence uses.  Rendered as a dispute tree.
``grounded-undefended`` — ``a ∉ GR``: ``W`` is the grounded extension, certified
    as above (strongly admissible, so ``W ⊆ GR``) and complete (it contains
    every argument it defends, so ``GR ⊆ W``); ``attackers`` lists every
    attacker of ``a`` that ``W`` does not attack (non-empty, else ``a`` would be
    defended and in ``W``).
``admissible`` / ``stable`` — ``a`` is credulously accepted under CO/PR (an
    admissible set is contained in a preferred, hence complete, extension) or
    ST: ``W ∋ a`` is admissible (resp. stable), with the defeater of every
    attacker of every member.
``refutation`` — no admissible (CO/PR) resp. stable (ST) set contains ``a``.  A
    refutation of a set ``T`` (the root has ``T = {a}``) is a tree whose node is
    either a *conflict* ``x R y`` inside ``T``, or a *rule* with a pivot and one
    refuted child ``T ∪ {c}`` for each ``c`` of a branch set that every wanted
    superset ``S ⊇ T`` must meet:
    ``defend``: pivot ``b`` attacks ``T``; branches: all attackers of ``b``
    (``S`` is admissible).  ``cover`` (ST only): pivot ``x``; branches ``x`` and
    all attackers of ``x`` (``S`` is stable).  Soundness is by induction on the
    tree; such a tree exists whenever the claim is true, since an undefended
    attacker (uncovered argument) exists in every ``T`` that is not itself
    admissible (stable).  Worst-case size is exponential (the problem is
    coNP-complete); :func:`explain` gives up past ``max_nodes`` nodes.
``counter-extension`` — ``a`` is not skeptically accepted: ``W ∌ a`` is a
    complete (CO) or stable (ST) extension, checked directly, or a preferred
    one (PR): admissible, with a ``maximality`` refutation of ``W ∪ {x}`` for
    every ``x ∉ W``.
``all-extensions`` — skeptical acceptance under PR/ST of an argument outside
    the grounded extension: the list of all extensions, each containing ``a``.
    Each is checked to be an admissible (PR) / stable (ST) set; that the list is
    complete is the one claim :func:`verify` checks by re-enumerating with
    :func:`reasoning.api.extensions` rather than from the certificate.  Under ST
    the list may be empty: with no stable extension at all, every argument is
    skeptically accepted vacuously, and the text says so.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from reasoning.framework import AF

Node = dict[str, Any]
"""A refutation node (JSON-ready): ``{"set": [...], "conflict": [x, y]}`` or
``{"set": [...], "rule": "defend"|"cover", "pivot": p, "branches": {c: Node}}``."""

EXPLAINED = frozenset({"GR", "CO", "PR", "ST"})
MODES = frozenset({"credulous", "skeptical"})
SEMANTICS_NAMES = {"GR": "grounded", "CO": "complete", "PR": "preferred", "ST": "stable"}


class ExplanationError(ValueError):
    """An explanation that does not hold for the framework."""


@dataclass(frozen=True)
class Explanation:
    """A certificate for the acceptance status of ``argument`` (see module docstring)."""

    argument: str
    semantics: str
    mode: str
    accepted: bool
    kind: str
    witness: frozenset[str] | None = None
    numbering: Mapping[str, int] = field(default_factory=dict)
    defence: Mapping[str, Mapping[str, str]] = field(default_factory=dict)
    attackers: tuple[str, ...] = ()
    refutation: Node | None = None
    maximality: Mapping[str, Node] = field(default_factory=dict)
    extensions: tuple[frozenset[str], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; ``tree`` is the dispute tree for ``strongly-admissible``."""
        out: dict[str, Any] = {
            "argument": self.argument,
            "semantics": self.semantics,
            "mode": self.mode,
            "accepted": self.accepted,
            "kind": self.kind,
            "witness": None if self.witness is None else sorted(self.witness),
            "numbering": dict(sorted(self.numbering.items())),
            "defence": {x: dict(sorted(d.items())) for x, d in sorted(self.defence.items())},
            "attackers": list(self.attackers),
            "refutation": self.refutation,
            "maximality": dict(sorted(self.maximality.items())),
            "extensions": [sorted(e) for e in self.extensions],
        }
        if self.kind == "strongly-admissible":
            out["tree"] = self._tree(self.argument, set())
        return out

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def _tree(self, x: str, expanded: set[str]) -> dict[str, Any]:
        """Dispute tree: proponent ``x``, each attacker (opponent) with its defeater
        as child; a proponent argument already expanded is not expanded again."""
        node: dict[str, Any] = {"proponent": x, "round": self.numbering.get(x)}
        if x in expanded:
            node["see_above"] = True
            return node
        expanded.add(x)
        node["attacks"] = [
            {"opponent": y, "defeated_by": self._tree(d, expanded)}
            for y, d in sorted(self.defence.get(x, {}).items())
        ]
        return node

    def to_text(self) -> str:
        """A human-readable rendering (dispute tree, defence table or refutation)."""
        status = "accepted" if self.accepted else "not accepted"
        lines = [f"{self.argument} is {status} ({self.mode}, {self.semantics}): {self.kind}"]
        if self.witness is not None:
            lines.append(f"witness: {{{', '.join(sorted(self.witness))}}}")
        if self.kind == "strongly-admissible":
            _text_tree(self._tree(self.argument, set()), 0, lines)
        elif self.defence:
            for x, d in sorted(self.defence.items()):
                for y, z in sorted(d.items()):
                    lines.append(f"  {y} attacks {x}; {z} defeats {y}")
        if self.attackers:
            lines.append(f"undefended attackers of {self.argument}: {', '.join(self.attackers)}")
        if self.refutation is not None:
            _text_refutation(self.refutation, 1, lines)
        for x, node in sorted(self.maximality.items()):
            lines.append(f"  adding {x} cannot be admissible:")
            _text_refutation(node, 2, lines)
        if self.kind == "all-extensions":
            lines.append(self._all_extensions_text())
        for e in self.extensions:
            lines.append(f"  extension {{{', '.join(sorted(e))}}}")
        return "\n".join(lines)

    def _all_extensions_text(self) -> str:
        """What an ``all-extensions`` certificate says: ``a`` is in each extension
        listed, or, with none, that skeptical acceptance holds vacuously."""
        name = SEMANTICS_NAMES.get(self.semantics, self.semantics)
        n = len(self.extensions)
        if n == 0:
            return (
                f"  there is no {name} extension, so {self.argument} is accepted skeptically, "
                "vacuously: no extension leaves it out"
            )
        return f"  {self.argument} is in each of the {n} {name} extension{'s' * (n > 1)}:"


def _text_tree(node: dict[str, Any], depth: int, lines: list[str]) -> None:
    pad = "  " * depth
    more = " (defended above)" if node.get("see_above") else ""
    lines.append(f"{pad}[P] {node['proponent']} (round {node['round']}){more}")
    for attack in node.get("attacks", ()):
        lines.append(f"{pad}  [O] {attack['opponent']}")
        _text_tree(attack["defeated_by"], depth + 2, lines)


def _text_refutation(node: Node, depth: int, lines: list[str]) -> None:
    pad = "  " * depth
    members = ", ".join(node["set"])
    if "conflict" in node:
        x, y = node["conflict"]
        lines.append(f"{pad}{{{members}}}: conflict, {x} attacks {y}")
        return
    defend = node["rule"] == "defend"
    what = "attacks the set" if defend else "must be in or attacked"
    if node["branches"]:
        then = f"try each of {', '.join(node['branches'])}"
    elif defend:
        then = f"no argument attacks {node['pivot']}, so nothing defends the set"
    else:
        then = "no argument can be added to settle it"
    lines.append(f"{pad}{{{members}}}: {node['pivot']} {what}; {then}")
    for child in node["branches"].values():
        _text_refutation(child, depth + 1, lines)


# -- framework helpers ---------------------------------------------------------------


class _View:
    """Attackers / targets of each argument as Python sets (explanations are small)."""

    def __init__(self, fw: AF) -> None:
        self.names = fw.names
        self.attackers: dict[str, set[str]] = {a: set() for a in fw.names}
        self.targets: dict[str, set[str]] = {a: set() for a in fw.names}
        for a, b in fw.attacks:
            self.attackers[b].add(a)
            self.targets[a].add(b)

    def attacked_by_set(self, s: frozenset[str] | set[str]) -> set[str]:
        return set().union(*(self.targets[x] for x in s))

    def conflict(self, s: frozenset[str] | set[str]) -> tuple[str, str] | None:
        return next(((x, y) for x in sorted(s) for y in sorted(self.targets[x]) if y in s), None)

    def defended(self, s: frozenset[str] | set[str]) -> set[str]:
        hit = self.attacked_by_set(s)
        return {a for a in self.names if self.attackers[a] <= hit}


def grounded_rounds(fw: AF) -> dict[str, int]:
    """Round at which each grounded argument enters ``F(∅) ⊆ F²(∅) ⊆ …`` (thesis §2.2.1)."""
    view = _View(fw)
    rounds: dict[str, int] = {}
    current: set[str] = set()
    k = 0
    while True:
        k += 1
        new = view.defended(current) - current
        if not new:
            return rounds
        rounds.update(dict.fromkeys(new, k))
        current |= new


def _defence_map(view: _View, members: frozenset[str], pick) -> dict[str, dict[str, str]]:
    """For each member and each of its attackers, a defeater chosen by ``pick``."""
    return {
        x: {y: pick(sorted(view.attackers[y] & members)) for y in sorted(view.attackers[x])}
        for x in members
    }


def _strong_witness(view: _View, rounds: dict[str, int], root: set[str]) -> tuple:
    """The part of the grounded extension used to defend ``root``, min-round defeaters."""
    grounded = frozenset(rounds)
    defence = _defence_map(view, grounded, lambda ds: min(ds, key=lambda d: (rounds[d], d)))
    witness: set[str] = set()
    stack = list(root)
    while stack:
        x = stack.pop()
        if x not in witness:
            witness.add(x)
            stack.extend(defence[x].values())
    w = frozenset(witness)
    return w, {x: rounds[x] for x in w}, {x: defence[x] for x in w}


class _Refuter:
    """Builds refutation trees (see module docstring) by a greedy pivot search."""

    def __init__(self, view: _View, stable: bool, max_nodes: int) -> None:
        self.view, self.stable, self.max_nodes = view, stable, max_nodes
        self.memo: dict[frozenset[str], Node | None] = {}

    def refute(self, t: frozenset[str]) -> Node | None:
        """A refutation of ``t``, or ``None`` when a wanted superset of ``t`` exists."""
        if t in self.memo:
            return self.memo[t]
        if len(self.memo) >= self.max_nodes:
            raise ExplanationError(f"refutation exceeds {self.max_nodes} nodes")
        self.memo[t] = None  # children strictly grow t, so no cycle reaches here
        view = self.view
        members = sorted(t)
        clash = view.conflict(t)
        if clash is not None:
            node: Node | None = {"set": members, "conflict": list(clash)}
        else:
            hit = view.attacked_by_set(t)
            options = [
                (len(view.attackers[b]), "defend", b, sorted(view.attackers[b]))
                for b in sorted(set().union(*(view.attackers[x] for x in t)) - hit)
            ]
            if self.stable:
                options += [
                    (len(view.attackers[x]) + 1, "cover", x, sorted({x} | view.attackers[x]))
                    for x in view.names
                    if x not in t and x not in hit
                ]
            node = None
            if options:
                _, rule, pivot, branch = min(options)
                children = {c: self.refute(t | {c}) for c in branch}
                if all(child is not None for child in children.values()):
                    node = {"set": members, "rule": rule, "pivot": pivot, "branches": children}
        self.memo[t] = node
        return node


# -- explain ---------------------------------------------------------------------------


def explain(
    fw: AF,
    argument: str,
    semantics: str = "GR",
    mode: str = "credulous",
    *,
    engine: str = "native",
    max_nodes: int = 100_000,
) -> Explanation:
    """Why ``argument`` is (not) accepted under ``semantics`` (GR, CO, PR, ST) in
    ``mode`` (credulous / skeptical); the certificate kinds are in the module docstring."""
    from reasoning.api import acceptance
    from reasoning.semantics import UnknownArgumentError, UnknownSemanticsError

    if semantics not in EXPLAINED:
        raise UnknownSemanticsError(
            f"explanations exist for {sorted(EXPLAINED)}, not {semantics!r}"
        )
    if mode not in MODES:
        raise ValueError(f"mode must be credulous or skeptical, not {mode!r}")
    if argument not in fw:
        raise UnknownArgumentError(f"argument {argument!r} is not in the framework")
    view = _View(fw)
    rounds = grounded_rounds(fw)
    base = {"argument": argument, "semantics": semantics, "mode": mode}
    skeptical = mode == "skeptical"
    if argument in rounds and (semantics == "GR" or skeptical):
        w, numbering, defence = _strong_witness(view, rounds, {argument})
        return Explanation(
            **base,
            accepted=True,
            kind="strongly-admissible",
            witness=w,
            numbering=numbering,
            defence=defence,
        )
    if semantics == "GR" or (skeptical and semantics == "CO"):
        w, numbering, defence = _strong_witness(view, rounds, set(rounds))
        if semantics == "CO":  # the grounded extension is a complete counter-extension
            return Explanation(**base, accepted=False, kind="counter-extension", witness=w)
        undefended = tuple(sorted(view.attackers[argument] - view.attacked_by_set(w)))
        return Explanation(
            **base,
            accepted=False,
            kind="grounded-undefended",
            witness=w,
            numbering=numbering,
            defence=defence,
            attackers=undefended,
        )
    answer = acceptance(fw, argument, semantics, mode=mode, engine=engine)
    if not skeptical and answer.accepted:
        w = frozenset(answer.witness)
        return Explanation(
            **base,
            accepted=True,
            kind="stable" if semantics == "ST" else "admissible",
            witness=w,
            defence=_defence_map(view, w, min),
        )
    if not skeptical:
        root = _Refuter(view, semantics == "ST", max_nodes).refute(frozenset({argument}))
        if root is None:
            raise ExplanationError(f"{argument!r} is credulously accepted; engine said no")
        return Explanation(**base, accepted=False, kind="refutation", refutation=root)
    if not answer.accepted:
        w = frozenset(answer.witness)
        maximality: dict[str, Node] = {}
        if semantics == "PR":
            refuter = _Refuter(view, False, max_nodes)
            for x in sorted(set(fw.names) - w):
                node = refuter.refute(w | {x})
                if node is None:
                    raise ExplanationError(f"counter-extension {sorted(w)} is not preferred")
                maximality[x] = node
        return Explanation(
            **base, accepted=False, kind="counter-extension", witness=w, maximality=maximality
        )
    from reasoning.api import extensions

    return Explanation(
        **base,
        accepted=True,
        kind="all-extensions",
        extensions=tuple(extensions(fw, semantics, engine=engine)),
    )


# -- verify ----------------------------------------------------------------------------


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ExplanationError(message)


def _check_defence(view: _View, e: Explanation, w: frozenset[str]) -> None:
    """``e.defence`` names, for every member and every attacker, a defeater in ``w``
    (and, for strongly admissible witnesses, one numbered lower)."""
    _require(set(e.defence) == set(w), "defence must list exactly the witness members")
    for x in w:
        _require(
            set(e.defence[x]) == view.attackers[x], f"defence of {x!r} must list all its attackers"
        )
        for y, d in e.defence[x].items():
            _require(d in w and y in view.targets[d], f"{d!r} in the witness does not defeat {y!r}")
            if e.kind in {"strongly-admissible", "grounded-undefended"}:
                _require(
                    e.numbering[d] < e.numbering[x],
                    f"defender {d!r} (round {e.numbering[d]}) is not introduced before "
                    f"{x!r} (round {e.numbering[x]})",
                )


def _check_strong(view: _View, e: Explanation, w: frozenset[str]) -> None:
    _require(view.conflict(w) is None, "witness is not conflict-free")
    _require(
        set(e.numbering) == set(w)
        and all(isinstance(k, int) and k >= 1 for k in e.numbering.values()),
        "numbering must give every witness member a positive integer",
    )
    _check_defence(view, e, w)


def _check_admissible(view: _View, w: frozenset[str]) -> None:
    _require(view.conflict(w) is None, f"{sorted(w)} is not conflict-free")
    hit = view.attacked_by_set(w)
    _require(all(view.attackers[x] <= hit for x in w), f"{sorted(w)} does not defend itself")


def _check_stable(view: _View, w: frozenset[str]) -> None:
    _require(view.conflict(w) is None, f"{sorted(w)} is not conflict-free")
    _require(set(view.names) - w <= view.attacked_by_set(w), f"{sorted(w)} is not stable")


def _check_refutation(view: _View, node: Node, t: frozenset[str], stable: bool) -> None:
    _require(frozenset(node.get("set", ())) == t, f"refutation node should be about {sorted(t)}")
    if "conflict" in node:
        x, y = node["conflict"]
        _require(x in t and y in t and y in view.targets.get(x, ()), f"no conflict {x}→{y}")
        return
    rule, pivot, branches = node.get("rule"), node.get("pivot"), node.get("branches", {})
    _require(pivot in view.attackers, f"unknown pivot {pivot!r}")
    if rule == "defend":
        _require(bool(view.targets[pivot] & t), f"pivot {pivot!r} does not attack {sorted(t)}")
        needed = view.attackers[pivot]
    else:
        _require(rule == "cover" and stable, f"rule {rule!r} is not allowed here")
        needed = {pivot} | view.attackers[pivot]
    _require(set(branches) == needed, f"branches at {pivot!r} must be exactly {sorted(needed)}")
    for c, child in branches.items():
        _check_refutation(view, child, t | {c}, stable)


def verify(fw: AF, explanation: Explanation) -> None:
    """Check ``explanation`` against ``fw``; raise :class:`ExplanationError` if it fails
    (a malformed certificate — missing keys, wrong types — fails too)."""
    try:
        _verify(fw, explanation)
    except (KeyError, TypeError, AttributeError, ValueError) as exc:
        if isinstance(exc, ExplanationError):
            raise
        raise ExplanationError(f"malformed explanation: {exc!r}") from exc


def _verify(fw: AF, explanation: Explanation) -> None:
    e, view, a = explanation, _View(fw), explanation.argument
    _require(a in fw, f"argument {a!r} is not in the framework")
    w = e.witness if e.witness is not None else frozenset()
    _require(w <= set(fw.names), "witness names unknown arguments")
    expected_accepted = e.kind in {"strongly-admissible", "admissible", "stable", "all-extensions"}
    _require(e.accepted == expected_accepted, f"{e.kind} cannot certify accepted={e.accepted}")
    if e.kind == "strongly-admissible":
        _require(a in w, "witness must contain the argument")
        _check_strong(view, e, w)
    elif e.kind == "grounded-undefended":
        _require(e.semantics == "GR" and a not in w, "not a grounded rejection")
        _check_strong(view, e, w)
        _require(view.defended(w) <= w, "witness is not complete (so not the grounded extension)")
        undefended = view.attackers[a] - view.attacked_by_set(w)
        _require(
            bool(e.attackers) and set(e.attackers) == undefended,
            f"undefended attackers of {a!r} are {sorted(undefended)}",
        )
    elif e.kind in {"admissible", "stable"}:
        _require(e.mode == "credulous" and a in w, "witness must contain the argument")
        _require((e.kind == "stable") == (e.semantics == "ST"), "wrong witness kind")
        (_check_stable if e.kind == "stable" else _check_admissible)(view, w)
        _check_defence(view, e, w)
    elif e.kind == "refutation":
        _require(e.mode == "credulous" and e.refutation is not None, "no refutation given")
        _check_refutation(view, e.refutation, frozenset({a}), e.semantics == "ST")
    elif e.kind == "counter-extension":
        _require(e.mode == "skeptical" and a not in w, "counter-extension must omit the argument")
        if e.semantics == "ST":
            _check_stable(view, w)
        else:
            _check_admissible(view, w)
        if e.semantics == "CO":
            _require(view.defended(w) <= w, "counter-extension is not complete")
        if e.semantics == "PR":
            _require(set(e.maximality) == set(fw.names) - w, "maximality must cover every outsider")
            for x, node in e.maximality.items():
                _check_refutation(view, node, w | {x}, False)
    elif e.kind == "all-extensions":
        from reasoning.api import extensions

        _require(e.mode == "skeptical" and e.semantics in {"PR", "ST"}, "wrong mode")
        for ext in e.extensions:
            _require(a in ext, f"extension {sorted(ext)} omits {a!r}")
            (_check_stable if e.semantics == "ST" else _check_admissible)(view, ext)
        actual = {frozenset(x) for x in extensions(fw, e.semantics)}
        _require(set(e.extensions) == actual, "the extension list is not complete")
    else:
        raise ExplanationError(f"unknown explanation kind {e.kind!r}")
