"""The built plant: one per machine, immutable, small to pickle.

A :class:`Plant` is the structure of a machine: its chain (Pinocchio model, names, limits),
its couplings, where each actuator acts (joint and attachment geometry) and which pump feeds
it. Every number a study may vary is in :class:`~hydrotraj.plant.params.Params` instead.

Working memory (Pinocchio models with a load attached, their Data and pools, IK solutions)
lives in the plant's :class:`Scratch`, built lazily in each thread that uses the plant and
never pickled: a Dask worker unpickles a plant of a few kB and builds its own.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar, TypeVar

import numpy as np

from hydrotraj.plant.chain import Chain, LoadedModel, attach_load
from hydrotraj.plant.coupling import Coupling
from hydrotraj.plant.geometry import Geometry
from hydrotraj.plant.kinematics import FixedChain
from hydrotraj.plant.linkage import FourBarGeometry
from hydrotraj.plant.params import (
    NO_LOAD_POINT,
    CylinderParams,
    LoadParams,
    MotorParams,
    ParameterError,
    Params,
    load_key,
)

T = TypeVar("T")


@dataclass(frozen=True, eq=False)
class ActuatorLayout:
    """Where an actuator acts.

    Attributes:
        kind: ``"cylinder"`` (two points), ``"cylinder_table"`` (length table),
            ``"cylinder_fourbar"`` (four-bar linkage) or ``"motor"``.
        joint: the independent joint it drives; column: that joint's index in q_ind.
        geometry: L(q) and r(q) for cylinders; None for motors.
    """

    name: str
    kind: str
    joint: str
    column: int
    geometry: Geometry | FourBarGeometry | None = None


@dataclass(frozen=True, eq=False)
class Linkage:
    """A four-bar linkage of an actuator, and where its brackets sit in the model's q.

    Attributes:
        actuator: the cylinder that drives through it; column: its joint's index in q_ind.
        rocker, coupler: q indices of the bracket joints (passive, nonlinear in q).
        geometry: the linkage's closed-form solution.
    """

    actuator: str
    column: int
    rocker: int
    coupler: int
    geometry: FourBarGeometry


@dataclass(frozen=True)
class PumpLayout:
    """A pump and the actuators it feeds (names)."""

    name: str
    feeds: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class Layout:
    """A plant's names and structure, without its Pinocchio model: what a result is reported
    with (small, and independent of the plant's working memory).

    Attributes:
        machine: the machine's name.
        joint_names, joint_kinds: (nq,) every joint; joint_limits: (nq, 2) rad or m.
        independent_names, independent_kinds: (n_ind,) the driven joints.
        actuators, pumps: as in the plant.
    """

    machine: str
    joint_names: tuple[str, ...]
    joint_kinds: tuple[str, ...]
    joint_limits: np.ndarray
    independent_names: tuple[str, ...]
    independent_kinds: tuple[str, ...]
    actuators: tuple[ActuatorLayout, ...]
    pumps: tuple[PumpLayout, ...]

    def joint_kind(self, joint: str) -> str:
        return self.joint_kinds[self.joint_names.index(joint)]


class Scratch:
    """Per-thread working memory of a plant: least-recently-used memos, one per kind.

    Keys say what a value depends on, their first item its kind (``("dynamics",
    load.key)``); a value is built once per thread by ``make`` and then reused. Each kind has
    its own bounded memo, so a long study over many loads does not evict the IK solutions.
    """

    SIZES: ClassVar[dict[str, int]] = {"ik": 256, "path": 256}
    DEFAULT_SIZE: ClassVar[int] = 16

    def __init__(self) -> None:
        self._memos: dict[Hashable, OrderedDict[Hashable, Any]] = {}

    def memo(
        self, key: tuple, make: Callable[[], T], errors: tuple[type[Exception], ...] = ()
    ) -> T:
        """The value for ``key``, made once. An exception of a type in ``errors`` is
        remembered like a value and raised again (an unreachable point stays unreachable)."""
        values = self._memos.setdefault(key[0], OrderedDict())
        try:
            values.move_to_end(key)
            found = values[key]
        except KeyError:
            try:
                found = make()
            except errors as err:
                found = _Failed(err)
            values[key] = found
            if len(values) > self.SIZES.get(key[0], self.DEFAULT_SIZE):
                values.popitem(last=False)
        if isinstance(found, _Failed):
            raise found.error
        return found


@dataclass(frozen=True)
class _Failed:
    error: Exception


@dataclass(frozen=True, eq=False)
class Plant:
    """A machine's structure (see the module docstring).

    Attributes:
        name: the machine's name.
        chain: the open chain (Pinocchio model, names, kinds, limits, links).
        coupling: reduced coordinates q = q0 + G q_ind.
        actuators: one per independent joint, in the machine's order.
        pumps: each feeding some actuators; an actuator is fed by at most one.
        load_link: the link a load is fixed to.
        linkages: the four-bar linkages of actuators that drive through brackets.
        collisions: (joint, radius in m) of the links kept clear of obstacles as capsules
            from the joint's origin to the next joint's (the last: to the load point).
    """

    name: str
    chain: Chain
    coupling: Coupling
    actuators: tuple[ActuatorLayout, ...]
    pumps: tuple[PumpLayout, ...]
    load_link: str
    linkages: tuple[Linkage, ...] = ()
    collisions: tuple[tuple[str, float], ...] = ()
    _local: threading.local = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_local", threading.local())

    def __repr__(self) -> str:
        """One line: the machine's name and what it is made of."""
        return (
            f"<Plant {self.name!r}: {self.chain.nq} joints ({len(self.independent_names)} "
            f"driven), {len(self.actuators)} actuators, {len(self.pumps)} pumps>"
        )

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        del state["_local"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        for key, value in state.items():
            object.__setattr__(self, key, value)
        object.__setattr__(self, "_local", threading.local())

    @property
    def scratch(self) -> Scratch:
        """This thread's working memory for the plant."""
        scratch = getattr(self._local, "scratch", None)
        if scratch is None:
            scratch = self._local.scratch = Scratch()
        return scratch

    @property
    def independent_names(self) -> tuple[str, ...]:
        return tuple(self.chain.joint_names[k] for k in self.coupling.independent)

    @property
    def independent_kinds(self) -> tuple[str, ...]:
        return tuple(self.chain.joint_kinds[k] for k in self.coupling.independent)

    @property
    def layout(self) -> Layout:
        return Layout(
            machine=self.name,
            joint_names=self.chain.joint_names,
            joint_kinds=self.chain.joint_kinds,
            joint_limits=self.chain.limits,
            independent_names=self.independent_names,
            independent_kinds=self.independent_kinds,
            actuators=self.actuators,
            pumps=self.pumps,
        )

    @cached_property
    def fixed_chain(self) -> FixedChain:
        """The chain's fixed kinematics as plain arrays (batched forward kinematics)."""
        return FixedChain.of(self.chain)

    @property
    def independent_limits(self) -> np.ndarray:
        """(n_ind, 2) limits of the independent joints (rad or m)."""
        return self.chain.limits[list(self.coupling.independent)]

    def loaded_model(self, load: LoadParams | None) -> LoadedModel:
        """This thread's copy of the model with ``load`` attached (built once per load); with
        no load, the bare machine and a frame at the load link's origin."""

        def attach() -> LoadedModel:
            if load is None:
                return attach_load(self.chain, self.load_link, 0.0, NO_LOAD_POINT, np.zeros((3, 3)))
            inertia = load.inertia_matrix()
            return attach_load(self.chain, self.load_link, load.mass_kg, load.com_m, inertia)

        return self.scratch.memo(("loaded", load_key(load)), attach)

    def actuator(self, name: str) -> ActuatorLayout:
        return next(a for a in self.actuators if a.name == name)

    def pump_of(self, actuator: str) -> PumpLayout | None:
        return next((p for p in self.pumps if actuator in p.feeds), None)

    def relief_pa(self, params: Params, actuator: str) -> float:
        """An actuator's relief pressure (Pa): its own, else its pump's (resolved now)."""
        own = params.actuator(actuator).p_relief_pa
        if own is not None:
            return own
        pump = self.pump_of(actuator)
        if pump is None:
            raise ParameterError(
                f"actuators.{actuator}.relief_pressure",
                "the actuator is fed by no pump, so it needs a relief pressure of its own",
            )
        return params.pump(pump.name).p_relief_pa

    def check(self, params: Params) -> None:
        """Raise :class:`ParameterError` unless ``params`` fit this plant and obey every rule.

        Remembered per thread for each (hashable, frozen) set of parameters: a study checks
        the same parameters once, however many trajectories it evaluates with them.
        """
        try:
            key = ("checked", params)
            hash(key)
        except TypeError:  # parameters holding something unhashable: check them every time
            self._check(params)
            return
        self.scratch.memo(key, lambda: self._check(params), errors=(ParameterError,))

    def _check(self, params: Params) -> None:
        _check_names(self, params)
        for path, problem in params.problems():
            raise ParameterError(path, problem)
        for layout, size in zip(self.actuators, params.actuators, strict=True):
            if isinstance(size, CylinderParams):
                relief = self.relief_pa(params, layout.name)
                pull = relief * size.annulus_area_m2 - size.p_return_pa * size.piston_area_m2
                if pull <= 0:
                    raise ParameterError(
                        f"actuators.{layout.name}.return_pressure",
                        f"return pressure leaves the cylinder no pulling force at its relief "
                        f"pressure of {relief / 1e5:g} bar",
                    )


def _check_names(plant: Plant, params: Params) -> None:
    expected = [
        (a.name, MotorParams if a.kind == "motor" else CylinderParams) for a in plant.actuators
    ]
    given = [(a.name, type(a)) for a in params.actuators]
    if given != expected:
        raise ParameterError(
            "actuators",
            f"the parameters are for actuators {[n for n, _ in given]} "
            f"({', '.join(t.__name__ for _, t in given)}), the plant has "
            f"{[n for n, _ in expected]}",
        )
    pumps, names = [p.name for p in params.pumps], [p.name for p in plant.pumps]
    if pumps != names:
        raise ParameterError(
            "pumps", f"the parameters are for pumps {pumps}, the plant has {names}"
        )
