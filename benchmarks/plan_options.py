"""``bench --planner-option FIELD=VALUE``: ``plan_grasp``'s settings changed for one run.

A field is one of :class:`handlegrasp.PlanConfig`'s (``fit_points``, ``budget``, ...) or, as
``synthesis.NAME``, one of :class:`handlegrasp.SynthesisConfig`'s (``synthesis.brace_below=0``
turns the braced strategy off, ``synthesis.spin=0`` the shake's rotation task). The changes
are a plain ``{field: value}`` dict: recorded as given in ``run.json`` and the report, part of
the run's identity, and held by each planner instance that takes them (pickled with it to the
worker processes), never by a class attribute.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from benchmarks.errors import BenchError
from handlegrasp.config import OPTIONS, PlanConfig
from handlegrasp.errors import InputError
from handlegrasp.synthesis.config import SynthesisConfig

__all__ = ["SYNTHESIS", "BENCH_SET", "option_fields", "plan_options", "applied"]

#: the prefix of a :class:`SynthesisConfig` field
SYNTHESIS = "synthesis."
#: PlanConfig fields the bench itself sets on every plan (``--sets``'s budget gives ``edges``,
#: the harness the fingertip radius), so a run cannot change them this way
BENCH_SET = ("edges", "fingertip_radius")


def option_fields() -> list[str]:
    """Every field ``--planner-option`` may change, in the configs' order."""
    top = [name for name in OPTIONS if name not in BENCH_SET and name != "synthesis"]
    return top + [SYNTHESIS + f.name for f in fields(SynthesisConfig)]


def plan_options(changes: Mapping[str, Any]) -> dict[str, Any]:
    """``plan_grasp`` keyword options from ``{field: value}`` changes (:func:`option_fields`):
    the ``synthesis.*`` ones gathered into one :class:`SynthesisConfig` (its other fields at
    their defaults).

    Raises
    ------
    BenchError
        An unknown field (the message lists the valid ones) or a value the configs refuse.
    """
    valid = option_fields()
    unknown = sorted(set(changes) - set(valid))
    if unknown:
        raise BenchError(f"unknown planner option(s) {unknown}; valid: {', '.join(valid)}")
    synthesis = {k[len(SYNTHESIS):]: v for k, v in changes.items() if k.startswith(SYNTHESIS)}
    opts = {k: v for k, v in changes.items() if not k.startswith(SYNTHESIS)}
    try:
        if synthesis:
            opts["synthesis"] = SynthesisConfig(**synthesis)
        PlanConfig.from_options(**opts)  # the plan's own checks of every value
    except InputError as exc:
        raise BenchError(f"planner option: {exc}") from exc
    return opts


def applied(config: PlanConfig, changes: Mapping[str, Any]) -> dict[str, Any]:
    """Each changed field's value as ``config`` (a plan's ``GraspPlan.config``) holds it: what
    the plan was made with, recorded with the trial (JSON-ready)."""
    out: dict[str, Any] = {}
    synthesis = config.synthesis if config.synthesis is not None else SynthesisConfig()
    for name in changes:
        if name.startswith(SYNTHESIS):
            value = synthesis.to_dict()[name[len(SYNTHESIS):]]
        else:
            value = config.to_dict()[name]
        out[name] = value
    return out
