"""What decides a study's rows: one SHA-256, and its parts, to say what changed.

A study's rows are decided by its input files (the bytes read: every number and rule of
the machine, its URDF, the task), by what was resolved from them or set in Python (the
parameters, the task, the plant's structure and numbers: its Pinocchio model, gravity,
limits, speeds, linkages), by its axes (their paths and every value) and by the options that
add a column (``--optimal``). Not by the study file's own bytes (the batch size and its
comments change no row), nor by where the files are. Each part is hashed on its own, so a
resume that meets other results can say which part changed (``machine.yaml changed since
these results (sha256 ab12cd34… → 9f8e7d6c…)``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

from hydrotraj.study.spec import Study

KEYS = ("plant", "parameters", "task", "axes")
"""The hashed parts beside the input files, in the order a difference is reported."""


def identity(study: Study, optimal: bool = False) -> dict:
    """``{"sha256": <the study's fingerprint>, "cases": C, "decides": {"inputs": [{"role",
    "path", "sha256"}], "plant", "parameters", "task", "axes": <sha256 each>, "optimal"}}``.
    """
    case = study.case
    inputs = [
        {"role": f.role, "path": f.path, "sha256": f.sha256}
        for f in case.inputs
        if f.role != "study"
    ]
    decides = {
        "inputs": inputs,
        "plant": _digest(case.plant),
        "parameters": _digest(case.params),
        "task": _digest(case.task),
        "axes": _digest([(a.path, a.parameter, a.target, a.values) for a in study.axes]),
        "optimal": bool(optimal),
    }
    return {"sha256": fingerprint(decides), "cases": study.count, "decides": decides}


def fingerprint(decides: dict) -> str:
    """The SHA-256 of what decides the rows (the files' paths left out: moving them changes
    no row)."""
    content = {k: v for k, v in decides.items() if k != "inputs"}
    content["inputs"] = [(f["role"], f["sha256"]) for f in decides["inputs"]]
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def what_changed(known: dict, now: dict) -> str:
    """What differs between the ``decides`` of earlier results and of this study, in words:
    ``machine.yaml changed since these results (sha256 ab12cd34… → 9f8e7d6c…)``."""
    old_files = {(f["role"], i): f for i, f in enumerate(_by_role(known.get("inputs", [])))}
    new_files = {(f["role"], i): f for i, f in enumerate(_by_role(now["inputs"]))}
    for key in sorted(set(old_files) | set(new_files)):
        old, new = old_files.get(key), new_files.get(key)
        if old is None or new is None:
            name = Path((old or new)["path"]).name
            return f"the {key[0]} file {name} was {'added' if old is None else 'removed'}"
        if old["sha256"] != new["sha256"]:
            return (
                f"{Path(new['path']).name} changed since these results (sha256 "
                f"{old['sha256'][:8]}… → {new['sha256'][:8]}…)"
            )
    if known.get("optimal") != now["optimal"]:
        return "these results were computed " + (
            "with --optimal" if known.get("optimal") else "without --optimal"
        )
    names = {"plant": "the machine", "parameters": "the parameters", "task": "the task"}
    for key in KEYS:
        if known.get(key) != now[key]:
            return f"{names.get(key, 'the ' + key)} differ from these results'"
    return "they were computed by another version of the study's fingerprint"


def _by_role(inputs: list) -> list[dict]:
    return sorted(inputs, key=lambda f: str(f.get("role"))) if isinstance(inputs, list) else []


def _digest(value: Any) -> str:
    hasher = hashlib.sha256()
    _feed(hasher, value)
    return hasher.hexdigest()


def _feed(hasher, value: Any) -> None:
    """Every number and name in ``value``, exactly (floats by their bits, arrays by their
    bytes), in a form that is the same in any process."""
    import numpy as np

    def put(tag: str, text: str | bytes = b"") -> None:
        data = text.encode() if isinstance(text, str) else text
        hasher.update(f"{tag}{len(data)}:".encode() + data)

    if value is None or isinstance(value, bool | int | str):
        put(type(value).__name__, repr(value))
    elif isinstance(value, float):
        put("f", value.hex())
    elif isinstance(value, np.ndarray):
        put("a", f"{value.dtype.str}{value.shape}")
        put("b", np.ascontiguousarray(value).tobytes())
    elif isinstance(value, np.generic):
        _feed(hasher, value.item())
    elif isinstance(value, tuple | list):
        put("(", str(len(value)))
        for item in value:
            _feed(hasher, item)
    elif isinstance(value, dict):
        put("{", str(len(value)))
        for key in sorted(value, key=repr):
            _feed(hasher, key)
            _feed(hasher, value[key])
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        put("d", type(value).__qualname__)
        for field in dataclasses.fields(value):
            if not field.name.startswith("_"):  # per-thread working memory
                _feed(hasher, field.name)
                _feed(hasher, getattr(value, field.name))
    else:
        _feed_pinocchio(hasher, value, put)


def _feed_pinocchio(hasher, value: Any, put) -> None:
    """Pinocchio's objects by their numbers (their reprs round them)."""
    import pinocchio as pin

    if isinstance(value, pin.SE3):
        _feed(hasher, value.homogeneous)
    elif isinstance(value, pin.Inertia):
        _feed(hasher, (float(value.mass), value.lever, value.inertia))
    elif isinstance(value, pin.Model):
        put("model", str(value.nq))
        _feed(hasher, value.gravity.vector)
        for i in range(value.njoints):
            _feed(hasher, (value.names[i], value.joints[i].shortname(), int(value.parents[i])))
            _feed(hasher, (value.jointPlacements[i], value.inertias[i]))
        for name in ("lowerPositionLimit", "upperPositionLimit", "velocityLimit", "effortLimit"):
            _feed(hasher, getattr(value, name))
        for frame in value.frames:
            _feed(hasher, (frame.name, int(frame.parentJoint), frame.placement))
    else:
        raise TypeError(f"cannot fingerprint a {type(value).__qualname__}")
