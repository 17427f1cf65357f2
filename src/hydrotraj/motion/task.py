"""What the machine is asked to do, as plain values: path points, their timing, the profile.

A :class:`Task` is what the task file says once read (SI, immutable, hashable); the IK, the
path and the trajectories are computed from it and the plant, never stored in it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from hydrotraj.errors import DomainError

PROFILES = ("cubic-via", "quintic", "trapezoidal", "s-curve")


class TaskError(DomainError):
    """A task that cannot be: an unknown profile, fewer than two path points."""


@dataclass(frozen=True)
class Target:
    """One path point: what it fixes of the machine's pose.

    Any of: ``position``, the load's centre of mass (3,) in the base frame (m); ``yaw``, the
    load link's x axis about the base z axis, and ``pitch``, that axis above the horizontal
    (rad); ``joints``, (name, value) of some independent joints (rad or m). Together (with
    the task's ``redundancy`` rules) they must fix every independent joint; the IK says what
    is missing. A point of joints alone gives every independent joint. ``within`` (m): a
    via point with a position that a plan may pass anywhere that near (the IK, and so the
    task's own path, passes the position itself).
    """

    name: str
    position: tuple[float, float, float] | None = None
    yaw: float | None = None
    pitch: float | None = None
    joints: tuple[tuple[str, float], ...] | None = None
    within: float | None = None

    def __post_init__(self) -> None:
        # Hashable and immutable whatever it was given: it keys the IK memo.
        if self.position is None and self.joints is None and self.yaw is self.pitch is None:
            raise TaskError(
                "", f"path point {self.name} needs a position, a yaw, a pitch or joint values"
            )
        if self.position is not None:
            position = tuple(float(c) for c in self.position)
            if len(position) != 3 or not all(map(math.isfinite, position)):
                raise TaskError(
                    "", f"path point {self.name}: expected a position of three finite numbers "
                    f"(m), found {self.position!r:.60}"
                )  # fmt: skip
            object.__setattr__(self, "position", position)
        if self.joints is not None:
            joints = self.joints.items() if isinstance(self.joints, dict) else self.joints
            joints = tuple((str(j), float(v)) for j, v in joints)
            names = [j for j, _ in joints]
            if len(set(names)) != len(names):
                raise TaskError("", f"path point {self.name}: a joint is given twice")
            object.__setattr__(self, "joints", joints)
        if self.within is not None:
            within = float(self.within)
            if self.position is None or not (math.isfinite(within) and within > 0):
                raise TaskError(
                    "", f"path point {self.name}: 'within' is a positive distance (m) from its "
                    "position"
                )  # fmt: skip
            object.__setattr__(self, "within", within)
        for name in ("yaw", "pitch"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, float(value))
        angles = [v for _, v in self.joints or ()] + [self.yaw or 0.0, self.pitch or 0.0]
        if not all(map(math.isfinite, angles)):
            raise TaskError("", f"path point {self.name}: its angles must be finite numbers")

    @property
    def in_joints_only(self) -> bool:
        """Whether the point gives joint values and nothing of the load's pose."""
        return self.position is None and self.yaw is None and self.pitch is None


REDUNDANCY_RULES = ("hold",)
"""What the IK does with an independent joint a path point does not give (``ik.redundancy``):
``hold`` keeps its value from the point before (the first point: the middle of its range)."""


@dataclass(frozen=True)
class Task:
    """A task: the load's path points, when they are passed, and how to move between them.

    Attributes:
        targets: (P,) path points.
        fractions: (P,) instants of the path points as fractions of the total duration, from 0
            to 1, strictly increasing.
        durations_s: the total durations to study (s).
        profile: the joint profile through the path points (one of :data:`PROFILES`).
        sample_rate_hz: samples per second of a trajectory (at least 50 per segment).
        blend_fraction: trapezoidal and s-curve only: blend duration / adjacent segment duration.
        branch: (joint, "positive" | "negative") pairs choosing between IK solutions.
        redundancy: (joint, rule) pairs: a rule of :data:`REDUNDANCY_RULES` for an
            independent joint wherever a path point does not give it.
    """

    name: str
    targets: tuple[Target, ...]
    fractions: tuple[float, ...]
    durations_s: tuple[float, ...]
    profile: str = "cubic-via"
    sample_rate_hz: float = 200.0
    blend_fraction: float = 1.0 / 3.0
    branch: tuple[tuple[str, str], ...] = ()
    redundancy: tuple[tuple[str, str], ...] = ()

    def __post_init__(self) -> None:
        if self.profile not in PROFILES:
            raise TaskError(
                "trajectory.profile",
                f"expected one of {', '.join(PROFILES)}, found {self.profile!r:.40}",
            )
        object.__setattr__(self, "targets", tuple(self.targets))
        object.__setattr__(self, "fractions", tuple(float(f) for f in self.fractions))
        object.__setattr__(self, "durations_s", tuple(float(d) for d in self.durations_s))
        object.__setattr__(self, "branch", tuple((str(j), str(b)) for j, b in self.branch))
        rules = tuple((str(j), str(r)) for j, r in self.redundancy)
        object.__setattr__(self, "redundancy", rules)
        if len(self.fractions) != len(self.targets) or len(self.targets) < 2:
            raise TaskError("path", "a task needs at least two path points, each with a fraction")
        for index in (0, len(self.targets) - 1):
            if self.targets[index].within is not None:
                raise TaskError(
                    f"path[{index}].within",
                    "the first and the last point are where the motion starts and ends: "
                    "'within' is for via points",
                )
        _check_timing(self)


def _check_timing(task: Task) -> None:
    """The bounds the task file's schema holds, for a Task made in Python too: a motion
    timed outside them is not the task (a blend beyond half a segment, a fraction past the
    end), so it must not be judged."""
    f = task.fractions
    if not all(map(math.isfinite, f)) or f[0] != 0.0 or f[-1] != 1.0:
        raise TaskError("timing.fractions", f"expected 0 first and 1 last, found {list(f)}")
    if any(b <= a for a, b in itertools.pairwise(f)):
        raise TaskError("timing.fractions", f"must be strictly increasing, found {list(f)}")
    if not task.durations_s or not all(math.isfinite(d) and d > 0 for d in task.durations_s):
        raise TaskError(
            "timing.durations", f"expected positive durations (s), found {list(task.durations_s)}"
        )
    if not (math.isfinite(task.sample_rate_hz) and task.sample_rate_hz > 0):
        raise TaskError("trajectory.sample_rate", "expected a positive sample rate (Hz)")
    if not 0.0 < task.blend_fraction <= 0.5:
        raise TaskError(
            "trajectory.blend_fraction",
            f"expected a fraction in (0, 0.5], found {task.blend_fraction!r}",
        )
    for joint, sign in task.branch:
        if sign not in ("positive", "negative"):
            raise TaskError(f"ik.branch.{joint}", f"expected positive or negative, found {sign!r}")
    for joint, rule in task.redundancy:
        if rule not in REDUNDANCY_RULES:
            raise TaskError(
                f"ik.redundancy.{joint}",
                f"expected one of {', '.join(REDUNDANCY_RULES)}, found {rule!r:.40}",
            )
