"""A case: a plant, its parameters and a task, with where they came from.

Everything derived (the IK at the path points, the models with the load attached) is computed
from these on demand and memoised on exactly what it depends on, so a case changed with
:meth:`Case.replace` or :func:`dataclasses.replace` never evaluates with a stale model.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from hydrotraj.motion.path import JointPath, plan_path
from hydrotraj.motion.task import Task
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import Trajectory, sample
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant
from hydrotraj.text import shown


@dataclass(frozen=True, eq=False)
class Case:
    """A machine (plant and parameters) and a task.

    Attributes:
        plant: the machine's structure, built once.
        params: its numbers and the load's (SI).
        task: the path points, their timing and the profile.
        machine_source, task_source: where the machine and the task came from (file paths),
            for messages and reports.
    """

    plant: Plant
    params: Params
    task: Task
    machine_source: str = "<machine>"
    task_source: str = "<task>"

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
        machine, task = self.machine_source, self.task_source
        for path, value in changes.items():
            note = f"{path} = {shown(value)}"
            if path.startswith("load."):
                task = _noted(task, note)
            else:
                machine = _noted(machine, note)
        return dataclasses.replace(self, params=params, machine_source=machine, task_source=task)

    def with_profile(self, profile: str) -> Case:
        """The case with another trajectory profile (the IK solutions do not change)."""
        return dataclasses.replace(self, task=dataclasses.replace(self.task, profile=profile))


def _noted(source: str, note: str) -> str:
    """``"machine.yaml (with a = 1, b = 2)"``: a source and the changes made to it."""
    if source.endswith(")") and " (with " in source:
        return f"{source[:-1]}, {note})"
    return f"{source} (with {note})"
