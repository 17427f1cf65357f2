"""A case: a plant, its parameters and a task, with where they came from.

Everything derived (the IK at the path points, the models with the load attached) is computed
from these on demand and memoised on exactly what it depends on, so a case changed with
:meth:`Case.replace` or :func:`dataclasses.replace` never evaluates with a stale model.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from hydrotraj.motion.path import JointPath, plan_path
from hydrotraj.motion.task import Task
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import Trajectory, sample
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.text import shown

if TYPE_CHECKING:  # files/ comes after the case in the pipeline: the type only
    from hydrotraj.files.provenance import InputFile


@dataclass(frozen=True)
class Project:
    """What a report says about the work: its title (empty: the machine and the task), its
    author and its date as written (empty: the report's own date)."""

    title: str = ""
    author: str = ""
    date: str = ""


@dataclass(frozen=True, eq=False)
class Case:
    """A machine (plant and parameters) and a task.

    Made by :func:`~hydrotraj.files.build.load_case` (files),
    :func:`~hydrotraj.files.build.case_from_dicts` (the same content as Python dicts), or
    directly from the evaluation core's objects, e.g. another task for a loaded machine::

        points = (Target("A", (5.5, -2.0, -0.8), yaw=0.0), Target("B", (3.8, 0.5, 2.4), yaw=0.8))
        task = Task("lift", points, fractions=(0.0, 1.0), durations_s=(6.0,))
        case = Case(loaded.plant, loaded.params.replace("load.mass", "1200 kg"), task)

    Made directly, the parameters are checked against the plant at once (names, counts,
    bounds, the plant's rules); the task's joint names and branch are checked against the
    plant when the path is planned (:meth:`path`).

    Attributes:
        plant: the machine's structure, built once.
        params: its numbers and the load's (SI).
        task: the path points, their timing and the profile.
        machine_source, task_source: where the machine and the task came from (file paths),
            for messages and reports.
        inputs: the files read (machine, its URDF, task) with their sizes and hashes, kept
            by :meth:`replace`; () if not from files.
        changes: what was changed since the files were read, as (``"machine"`` or
            ``"task"``, ``"actuators.lift_cylinder.bore = '125 mm'"``), in order; the
            sources note the same for messages.
        project: the report's title, author and date (the task file's ``project``).

    Raises:
        TypeError: a plant, params or task of another type (a dict: see ``case_from_dicts``).
        ParameterError: parameters that do not fit the plant (another actuator or pump, a
            value out of bounds, a return pressure its relief cannot overcome).
    """

    plant: Plant
    params: Params
    task: Task
    machine_source: str = "<machine>"
    task_source: str = "<task>"
    inputs: tuple[InputFile, ...] = ()
    changes: tuple[tuple[str, str], ...] = ()
    project: Project = Project()

    def __post_init__(self) -> None:
        for name, kind in (("plant", Plant), ("params", Params), ("task", Task)):
            value = getattr(self, name)
            if not isinstance(value, kind):
                raise TypeError(
                    f"Case {name}: expected a {kind.__name__}, found {type(value).__name__}"
                )
        # Memoised per thread on the (hashable) parameters: a copy of a checked case with
        # another task costs nothing here.
        self.plant.check(self.params)

    def __repr__(self) -> str:
        """One line: the machine, the task, where they came from (the plant's Pinocchio
        model would fill pages)."""
        task = self.task
        durations = ", ".join(f"{d:g}" for d in task.durations_s)
        return (
            f"<Case {self.plant.name!r} ({self.machine_source}) with task {task.name!r} "
            f"({self.task_source}): {len(self.plant.independent_names)} driven joints, "
            f"{len(task.targets)} path points, {durations} s>"
        )

    def path(self) -> JointPath:
        """The joint path through the IK solutions at the path points (memoised).

        Raises:
            UnreachableError: a path point the machine cannot reach.
        """
        return plan_path(self.plant, self.params.load, self.task)

    def trajectory(self, duration_s: float, t: np.ndarray | None = None) -> Trajectory:
        """The task's profile over ``duration_s``, sampled at the task's rate (or at ``t``).

        Raises:
            UnreachableError, SamplingError: see :meth:`path` and
                :func:`~hydrotraj.motion.trajectory.sample`.
        """
        law = UniformTimeLaw(duration_s)
        return sample(self.path(), law, self.task.sample_rate_hz, t)

    def replace(self, path: str, value: Any) -> Case:
        """The case with one parameter changed (see :meth:`Params.replace`)."""
        return self.replace_many({path: value})

    def replace_many(self, changes: Mapping[str, Any]) -> Case:
        """The case with parameters changed, checked against the plant at once.

        The sources say what was changed, so an error later names the change, not the file's
        value: ``machine.yaml (with actuators.lift_cylinder.bore = '125 mm')``.

        Raises:
            ParameterError: a path or value the files would refuse, or a rule of the plant
                (a return pressure the pump's relief cannot overcome).
        """
        params = self.params.replace_many(changes)
        self.plant.check(params)
        case = dataclasses.replace(self, params=params)
        for path, value in changes.items():
            case = case._noted("task" if path.startswith("load.") else "machine", path, value)
        return case

    def with_profile(self, profile: str) -> Case:
        """The case with another trajectory profile (the IK solutions do not change); the
        task's source says so, as for :meth:`replace_many`."""
        if profile == self.task.profile:
            return self
        case = dataclasses.replace(self, task=dataclasses.replace(self.task, profile=profile))
        return case._noted("task", "profile", profile)

    def _noted(self, file: str, path: str, value: Any) -> Case:
        """The case with a change noted in its changes and in the source it belongs to."""
        note = f"{path} = {shown(value)}"
        source = self.task_source if file == "task" else self.machine_source
        noted = _noted(source, note)
        sources = {"task_source": noted} if file == "task" else {"machine_source": noted}
        return dataclasses.replace(self, changes=(*self.changes, (file, note)), **sources)


def _noted(source: str, note: str) -> str:
    """``"machine.yaml (with a = 1, b = 2)"``: a source and the changes made to it."""
    if source.endswith(")") and " (with " in source:
        return f"{source[:-1]}, {note})"
    return f"{source} (with {note})"
