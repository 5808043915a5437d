"""Public reasoning API (DESIGN.md): tasks EE, SE, DC, DS, CE over any semantics.

``engine`` is ``"native"`` (:mod:`reasoning.native`), ``"asp"``
(:mod:`reasoning.asp.engine`) or ``"both"``, which runs both engines, raises
:class:`~reasoning.semantics.CrosscheckError` on any difference and has each
engine confirm the other's witnesses (a witness ``W`` is confirmed by asking
the other engine for an extension ``E`` with ``W ⊆ E`` and ``E ∩ (AR∖W) = ∅``).

Dung codes (:data:`~reasoning.semantics.SEMANTICS`) on a BAF use its attacks
only.  Codes in ``reasoning.bipolar.BIPOLAR_SEMANTICS`` are delegated to
``reasoning.bipolar.bipolar_extensions``; SE, DC, DS and CE then read the
enumerated list.  Results are sorted by ``tuple(sorted(extension))``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from types import ModuleType
from typing import Literal

from reasoning import bipolar, native
from reasoning.asp import engine as asp
from reasoning.engine import Engine
from reasoning.framework import AF, check_framework
from reasoning.semantics import (
    CrosscheckError,
    UnknownArgumentError,
    check_semantics,
)

Extension = frozenset[str]
EngineName = Literal["native", "asp", "both"]
Mode = Literal["credulous", "skeptical"]
ENGINES: dict[str, tuple[Engine, ...]] = {
    "native": (native.ENGINE,),
    "asp": (asp.ENGINE,),
    "both": (native.ENGINE, asp.ENGINE),
}


@dataclass(frozen=True)
class Acceptance:
    """Answer to DC/DS: for credulous YES ``witness`` is an extension containing the
    argument, for skeptical NO an extension without it; otherwise ``None``."""

    accepted: bool
    witness: Extension | None


def _sorted(exts: Iterable[Extension]) -> list[Extension]:
    return sorted(exts, key=lambda e: tuple(sorted(e)))


def _engines(engine: str) -> tuple[Engine, ...]:
    try:
        return ENGINES[engine]
    except KeyError:
        raise ValueError(f"unknown engine {engine!r}; known: native asp both") from None


def _bipolar(semantics: str) -> ModuleType | None:
    """``reasoning.bipolar`` when it defines ``semantics`` (a bipolar code), else ``None``."""
    return bipolar if semantics in bipolar.BIPOLAR_SEMANTICS else None


def _find(
    fw: AF,
    semantics: str,
    engine: str,
    include: Extension = frozenset(),
    exclude: Extension = frozenset(),
) -> Extension | None:
    """``Engine.find_extension`` on the chosen engine(s), cross-checked for ``both``."""
    check_framework(fw)
    check_semantics(semantics)
    engines = _engines(engine)
    found = [e.find_extension(fw, semantics, include, exclude) for e in engines]
    if len(engines) > 1:
        task = f"{semantics} extension ⊇ {sorted(include)} avoiding {sorted(exclude)}"
        if len({w is None for w in found}) > 1:
            raise CrosscheckError(f"{task}: native found {found[0]}, asp found {found[1]}")
        everything = frozenset(fw.names)
        for w, other in zip(found, reversed(engines), strict=True):
            if w is not None and other.find_extension(fw, semantics, w, everything - w) != w:
                raise CrosscheckError(f"{task}: {other.name} rejects witness {sorted(w)}")
    return found[0]


def extensions(fw: AF, semantics: str, engine: EngineName = "native") -> list[Extension]:
    """All ``semantics``-extensions of ``fw`` (task EE), sorted deterministically."""
    check_framework(fw)
    bipolar = _bipolar(semantics)
    if bipolar is not None:
        return _sorted(bipolar.bipolar_extensions(fw, semantics, engine))
    check_semantics(semantics)
    results = [_sorted(e.extensions(fw, semantics)) for e in _engines(engine)]
    if len(results) > 1 and results[0] != results[1]:
        only_native = [sorted(e) for e in results[0] if e not in results[1]]
        only_asp = [sorted(e) for e in results[1] if e not in results[0]]
        raise CrosscheckError(
            f"EE-{semantics}: only native {only_native}, only asp {only_asp}"
            + ("" if only_native or only_asp else " (duplicates)")
        )
    return results[0]


def some_extension(fw: AF, semantics: str, engine: EngineName = "native") -> Extension | None:
    """Some ``semantics``-extension (task SE), or ``None`` if there is none (only ST)."""
    bipolar = _bipolar(semantics)
    if bipolar is not None:
        return next(iter(extensions(fw, semantics, engine)), None)
    return _find(fw, semantics, engine)


def count_extensions(fw: AF, semantics: str, engine: EngineName = "native") -> int:
    """The number of ``semantics``-extensions (task CE)."""
    return len(extensions(fw, semantics, engine))


def acceptance(
    fw: AF,
    argument: str,
    semantics: str,
    mode: Mode = "credulous",
    engine: EngineName = "native",
) -> Acceptance:
    """Credulous (DC: in some extension) or skeptical (DS: in every extension)
    acceptance of ``argument``, with a witness (see :class:`Acceptance`).

    Dung semantics search directly for an extension containing the argument
    (DC) or for a counter-example without it (DS).  With no extensions at all
    (ST only) every argument is skeptically accepted, as in ICCMA.
    """
    check_framework(fw)
    if argument not in fw:
        raise UnknownArgumentError(f"argument {argument!r} is not in the framework")
    if mode not in ("credulous", "skeptical"):
        raise ValueError(f"unknown mode {mode!r}; known: credulous skeptical")
    credulous = mode == "credulous"
    target = frozenset([argument])
    if _bipolar(semantics) is not None:
        exts = extensions(fw, semantics, engine)
        witness = next((e for e in exts if (argument in e) == credulous), None)
    elif credulous:
        witness = _find(fw, semantics, engine, include=target)
    else:
        witness = _find(fw, semantics, engine, exclude=target)
    return Acceptance(accepted=(witness is not None) == credulous, witness=witness)


def accepted(
    fw: AF,
    argument: str,
    semantics: str,
    mode: Mode = "credulous",
    engine: EngineName = "native",
) -> bool:
    """``acceptance(...).accepted``."""
    return acceptance(fw, argument, semantics, mode, engine).accepted


def grounded(fw: AF) -> Extension:
    """The grounded extension by the native linear-time propagation (fast path)."""
    check_framework(fw)
    return native.grounded(fw)
