"""A case: a plant, its parameters and a task, with where they came from.

Everything derived (the IK at the path points, the models with the load attached) is computed
from these on demand and memoised on exactly what it depends on, so a case changed with
:meth:`Case.replace` or :func:`dataclasses.replace` never evaluates with a stale model.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from hydrotraj.motion.path import JointPath, plan_path
from hydrotraj.motion.task import Task
from hydrotraj.motion.timelaw import UniformTimeLaw
from hydrotraj.motion.trajectory import Trajectory, sample
from hydrotraj.plant.params import Params
from hydrotraj.plant.plant import Plant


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
        return dataclasses.replace(self, params=self.params.replace(path, value))

    def with_profile(self, profile: str) -> Case:
        """The case with another trajectory profile (the IK solutions do not change)."""
        return dataclasses.replace(self, task=dataclasses.replace(self.task, profile=profile))
