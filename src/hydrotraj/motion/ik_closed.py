"""Closed-form IK of a slewing crane with a planar boom and jib, where the plant has one.

The structure is read from the built plant (the Pinocchio model's joint frames at the
coupling's rest q0, the chain's axes, the coupling matrix G), never from names or a DH table,
so a URDF crane of the same structure is recognised as well:

- every joint revolute, no bracket linkages; joints 0, 1, 2 the independent slew (axis
  vertical), boom and jib (axes horizontal and parallel);
- after the jib, joints with axes parallel to the boom's (a pantograph's level joint, a tilt)
  and then joints whose axes pass through the load's centre of mass (rotators);
- the planar joints' angle sums, linear in q_ind (G), such that the load's position is
  ``O + R(γ1) D1 + R(γ2) D2 [+ R(γT) D3]`` in the boom's plane: γ1 the boom's, γ2 boom + jib,
  γT a free tilt's sum; a levelled wrist (sum constant) adds a constant.

Three forms of a point are solved, each with as many components as free joints:

- ``position`` of a slew-boom-jib crane (three independent joints);
- ``position`` and ``yaw`` with a levelled wrist and a rotator (the example crane);
- ``position`` and ``pitch`` with a free tilt whose link carries the load (a tilting fork).

Every solution is listed: the slew towards the point or away from it (the arm reaching back
over the column), the knuckle up or down, for a pitch both ways the load's axis can face. The
caller (:func:`hydrotraj.motion.ik._solve_in`) filters and chooses among them exactly as the
numerical search does; a point with no solution inside the limits, and any other form, goes to
the numerical search, whose errors say why.

Each solution is checked by the model's forward kinematics: a residual above
:data:`VERIFY` means the structure was misread, and the whole point goes to the numerical
search.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hydrotraj.motion.task import Target
from hydrotraj.plant.chain import Chain, LoadedModel
from hydrotraj.plant.plant import Plant

GEOMETRY = 1e-10
"""Tolerance (m, or of unit vectors) of the structure tests: a DH table or a URDF with
90 deg rotations leaves ~1e-16; a machine that misses by more is not of this structure."""
VERIFY = 1e-10
"""Largest residual (m, rad) of a closed-form solution by the model's forward kinematics."""
STRETCH = 1e-12
"""A knuckle cosine beyond ±1 by less than this is the arm at full stretch (rounding)."""

NEAR_AXIS = 1e-3
"""A load this close (m, along the boom's plane) to the slew axis, where the slew's two ways
meet, is left to the search: there the slew barely moves the load, and the search's residual
leaves it loose."""

_UP = np.array([0.0, 0.0, 1.0])


def _rot(angle: float) -> np.ndarray:
    """(2, 2) rotation by ``angle`` (rad) in the boom's plane."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _angle(v: np.ndarray) -> float:
    return math.atan2(v[1], v[0])


@dataclass(frozen=True)
class Crane:
    """A recognised slew-boom-jib structure (all vectors at the coupling's rest q0).

    Attributes:
        form: ``"position"``, ``"yaw"`` or ``"pitch"``: what a point gives beside its position.
        n: independent joints (3 or 4); wrist: the fourth one's column (rotator or tilt), or -1.
        slew_axis: (2,) m, where the slew axis meets the base's xy plane; slew_sign: +1 if it
            points up.
        e1, w1: (3,) unit horizontal vectors at slew 0: the boom plane's outward axis
            (up × w1) and the boom's axis; (e1, up) are the plane's coordinates, a turn about
            w1 by β a rotation R(β) in them.
        pivot: (3,) m the boom pivot at slew 0; lateral: m the load's constant offset along w1
            from the slew axis; outward: m the pivot's along e1.
        offset: (2,) m the constant part of the load's position relative to the pivot in the
            plane (e1, up); D1, D2, D3: (2,) m the vectors the boom's, boom + jib's and the
            tilt's angle sums turn.
        g1, g2, gT: (n,) those angle sums (rad) per unit of q_ind.
        yaw0: rad the load's yaw at q_ind = 0; yaw_rate: (n,) its change per unit of q_ind.
        psi0: rad the angle of the load's x axis in the plane at q_ind = 0 (pitch form).
    """

    form: str
    n: int
    wrist: int
    slew_axis: np.ndarray
    slew_sign: float
    e1: np.ndarray
    w1: np.ndarray
    pivot: np.ndarray
    lateral: float
    outward: float
    offset: np.ndarray
    D1: np.ndarray
    D2: np.ndarray
    D3: np.ndarray
    g1: np.ndarray
    g2: np.ndarray
    gT: np.ndarray  # noqa: N815
    yaw0: float = 0.0
    yaw_rate: np.ndarray | None = None
    psi0: float = 0.0

    def solves(self, target: Target) -> bool:
        """Whether a point of this form (its position, and its yaw or pitch as the form asks)."""
        if target.position is None or target.joints:
            return False
        has_yaw, has_pitch = target.yaw is not None, target.pitch is not None
        return (has_yaw, has_pitch) == (self.form == "yaw", self.form == "pitch")

    def solutions(self, target: Target) -> list[np.ndarray] | None:
        """Every exact solution (n,) of q_ind, angles in [-π, π): the caller turns them into
        the limits. Empty where the point is out of reach of the arm; None where the point
        has infinitely many or nearly so (where the slew's two ways meet, over the axis)."""
        position = np.asarray(target.position, dtype=float)
        delta = position[:2] - self.slew_axis
        if 0.0 <= float(delta @ delta) - self.lateral**2 < NEAR_AXIS**2:
            return None  # the load's distance along e1 from the slew axis below NEAR_AXIS
        found = []
        for slew, radial in self._slews(position):
            planar = np.array([radial - self.outward, target.position[2] - self.pivot[2]])
            for wrist_sum in self._wrist_sums(target):
                reach = planar - self.offset - _rot(wrist_sum) @ self.D3
                for boom, jib in _two_link(reach, self.D1, self.D2):
                    found.append(self._joints(slew, boom, jib, wrist_sum, target))
        return found

    def _slews(self, position: np.ndarray) -> list[tuple[float, float]]:
        """(slew angle rad, the load's distance m along e1 from the slew axis) of the two ways
        of facing the point: towards it, or away with the arm reaching back."""
        delta = position[:2] - self.slew_axis
        across = float(delta @ delta) - self.lateral**2
        if across < 0.0:
            return []
        radial = math.sqrt(across)
        found = []
        for r in (radial, -radial):
            # The load's horizontal offset from the axis at slew 0, to be turned onto delta.
            at_zero = r * self.e1[:2] + self.lateral * self.w1[:2]
            slew = self.slew_sign * (_angle(delta) - _angle(at_zero))
            found.append((float(wrap(slew)), r))
        return found

    def _wrist_sums(self, target: Target) -> list[float]:
        """The tilt's angle sum γT (rad): for a pitch, both ways the load's x axis can face
        (outwards at the pitch, or backwards); 0 where no tilt is free."""
        if self.form != "pitch":
            return [0.0]
        pitch = float(target.pitch)  # type: ignore[arg-type]
        # Both ways even where they meet (the axis vertical): the caller sees them near.
        return [float(wrap(psi - self.psi0)) for psi in (pitch, math.pi - pitch)]

    def _joints(
        self, slew: float, boom_sum: float, jib_sum: float, wrist_sum: float, target: Target
    ) -> np.ndarray:
        """(n,) q_ind from the slew and the angle sums γ1, γ2 (and γT): G's rows inverted."""
        q = np.zeros(self.n)
        q[0] = slew
        q[1] = boom_sum / self.g1[1]
        q[2] = (jib_sum - self.g2[1] * q[1]) / self.g2[2]
        if self.form == "pitch":
            rest = wrist_sum - self.gT[:3] @ q[:3]
            q[self.wrist] = rest / self.gT[self.wrist]
        elif self.form == "yaw":
            rate = self.yaw_rate
            assert rate is not None
            rest = float(target.yaw) - self.yaw0 - rate[:3] @ q[:3]  # type: ignore[arg-type]
            q[self.wrist] = rest / rate[self.wrist]
        return np.asarray(wrap(q), dtype=float)


def wrap(angle: np.ndarray | float) -> np.ndarray | float:
    """Angles (rad) to [-π, π)."""
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


def _two_link(target: np.ndarray, d1: np.ndarray, d2: np.ndarray) -> list[tuple[float, float]]:
    """(γ1, γ2) rad with R(γ1) d1 + R(γ2) d2 = target (2,) m: knuckle one way, then the other
    (the same twice at full stretch or folded flat); none out of reach."""
    l1, l2 = math.hypot(d1[0], d1[1]), math.hypot(d2[0], d2[1])
    tx, ty = float(target[0]), float(target[1])
    cosine = (tx * tx + ty * ty - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    if abs(cosine) > 1.0 + STRETCH:
        return []
    knuckle = math.acos(min(1.0, max(-1.0, cosine)))
    # R(γ2 - γ1) d2 makes the angle `knuckle` with d1. At full stretch both ways are one
    # pose, listed twice: the caller sees the singular pose by their nearness.
    found = []
    base = math.atan2(d1[1], d1[0]) - math.atan2(d2[1], d2[0])
    for turn in (knuckle, -knuckle):
        delta = turn + base
        c, s = math.cos(delta), math.sin(delta)
        arm_x = d1[0] + c * d2[0] - s * d2[1]
        arm_y = d1[1] + s * d2[0] + c * d2[1]
        gamma1 = math.atan2(ty, tx) - math.atan2(arm_y, arm_x)
        found.append((gamma1, gamma1 + delta))
    return found


_CACHE: weakref.WeakKeyDictionary[LoadedModel, Crane | None] = weakref.WeakKeyDictionary()


def crane_of(plant: Plant, loaded: LoadedModel) -> Crane | None:
    """The plant's closed-form structure with this load, or None where it has none (once per
    loaded model: the load's centre of mass is part of the structure)."""
    try:
        return _CACHE[loaded]
    except KeyError:
        crane = _CACHE[loaded] = recognise(plant, loaded)
        return crane


def recognise(plant: Plant, loaded: LoadedModel) -> Crane | None:
    """Read the structure (see the module docstring) from the plant and the loaded model."""
    chain, coupling = plant.chain, plant.coupling
    G = coupling.G
    n = G.shape[1]
    if (
        plant.linkages
        or chain.nq < 3
        or loaded.model.nq != chain.nq
        or any(kind != "revolute" for kind in chain.joint_kinds)
        or coupling.independent[:3] != (0, 1, 2)
        or n not in (3, 4)
        or not np.all(np.isclose(G, np.round(G), rtol=0.0, atol=1e-15))
    ):
        return None
    frames = _frames(chain, loaded, coupling.q0)
    origins, axes, com, load_rotation = frames
    s0 = float(axes[0] @ _UP)
    w1 = axes[1]
    if abs(abs(s0) - 1.0) > GEOMETRY or abs(w1 @ _UP) > GEOMETRY:
        return None
    # Planar joints (axes parallel to the boom's) first after the jib, then rotators.
    planar = [1, 2]
    k = 3
    while k < chain.nq and np.linalg.norm(np.cross(axes[k], w1)) < GEOMETRY:
        planar.append(k)
        k += 1
    if np.linalg.norm(np.cross(axes[2], w1)) >= GEOMETRY:
        return None
    rotators = list(range(k, chain.nq))
    for r in rotators:
        if np.linalg.norm(np.cross(com - origins[r], axes[r])) > GEOMETRY:
            return None  # a wrist joint that moves the load's centre: not this structure
    e1 = np.cross(_UP, w1)
    plane = np.column_stack([e1, _UP])  # (3, 2): world -> plane coordinates by plane.T
    sums, links = _planar_terms(G, planar, axes, origins, com, plane)
    arm = _arm(sums, links)
    if arm is None:
        return None
    pivot = origins[1]
    from_axis = pivot - origins[0]
    common = dict(
        n=n,
        slew_axis=origins[0][:2].copy(),
        slew_sign=math.copysign(1.0, s0),
        e1=e1,
        w1=w1,
        pivot=pivot,
        lateral=float((com - origins[0]) @ w1),
        outward=float(from_axis @ e1),
        **arm,
    )
    x_axis = load_rotation[:, 0]
    if n == 3:
        return Crane(form="position", wrist=-1, **common)
    if np.any(arm["gT"]):
        return _pitch_form(common, sums[-1], arm["gT"], rotators, x_axis, plane)
    return _yaw_form(common, G, sums[-1], rotators, axes, x_axis)


def _planar_terms(
    G: np.ndarray,
    planar: list[int],
    axes: np.ndarray,
    origins: np.ndarray,
    com: np.ndarray,
    plane: np.ndarray,
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Per planar joint (boom first): its angle sum (n,) rad per unit of q_ind (the signed
    angles of it and the planar joints before it, through G), and the (2,) m vector in the
    plane from its axis to the next planar joint's (the last one's: to the load's centre),
    at q0. The load's centre is then the pivot + Σ R(sum · q_ind) vector."""
    w1 = axes[planar[0]]
    sums, links = [], []
    total = np.zeros(G.shape[1])
    for i, j in enumerate(planar):
        total = total + float(axes[j] @ w1) * G[j]
        sums.append(total.copy())
        end = origins[planar[i + 1]] if i + 1 < len(planar) else com
        links.append(plane.T @ (end - origins[j]))
    return sums, links


def _arm(sums: list[np.ndarray], links: list[np.ndarray]) -> dict[str, np.ndarray] | None:
    """The planar terms folded into a two-link arm: the boom's sum g1 (boom alone), boom +
    jib's g2, a free tilt's gT (column 3); each later term turns with one of them or is
    constant (a levelled wrist). None where a sum follows the slew or anything else."""
    n = len(sums[0])
    g1, g2 = sums[0], sums[1]
    if any(g[0] != 0.0 for g in sums):
        return None  # an angle sum that follows the slew
    if g1[1] == 0.0 or g2[2] == 0.0 or np.any(g1[2:]) or np.any(g2[3:]):
        return None
    offset, D1, D2, D3 = np.zeros(2), links[0].copy(), links[1].copy(), np.zeros(2)
    gT = np.zeros(n)
    for g, link in zip(sums[2:], links[2:], strict=True):
        if not np.any(g):
            offset = offset + link
        elif np.array_equal(g, g1):
            D1 = D1 + link
        elif np.array_equal(g, g2):
            D2 = D2 + link
        elif n == 4 and g[3] != 0.0 and (not np.any(gT) or np.array_equal(g, gT)):
            gT, D3 = g, D3 + link
        else:
            return None
    if min(np.linalg.norm(D1), np.linalg.norm(D2)) < GEOMETRY:
        return None  # no arm to bend: not a two-link arm
    return {"offset": offset, "D1": D1, "D2": D2, "D3": D3, "g1": g1, "g2": g2, "gT": gT}


def _pitch_form(
    common: dict,
    last: np.ndarray,
    gT: np.ndarray,
    rotators: list[int],
    x_axis: np.ndarray,
    plane: np.ndarray,
) -> Crane | None:
    """A free tilt (column 3) whose link carries the load: its x axis in the plane turns with
    the tilt's angle sum, and no rotator turns it out of the plane."""
    if rotators or not np.array_equal(last, gT) or abs(abs(gT[3]) - 1.0) > 0.0:
        return None
    if abs(x_axis @ common["w1"]) > GEOMETRY:
        return None
    return Crane(form="pitch", wrist=3, psi0=_angle(plane.T @ x_axis), **common)


def _yaw_form(
    common: dict,
    G: np.ndarray,
    last: np.ndarray,
    rotators: list[int],
    axes: np.ndarray,
    x_axis: np.ndarray,
) -> Crane | None:
    """A levelled wrist (the planar angle sum constant) with vertical rotators, one of them
    free (column 3), and the load's x axis horizontal: yaw = yaw0 + yaw_rate · q_ind."""
    if np.any(last) or not rotators or abs(x_axis @ _UP) > GEOMETRY:
        return None
    rate = np.zeros(common["n"])
    rate[0] = common["slew_sign"]
    for r in rotators:
        up = float(axes[r] @ _UP)
        if abs(abs(up) - 1.0) > GEOMETRY:
            return None
        rate = rate + math.copysign(1.0, up) * G[r]
    if np.any(rate[1:3]) or abs(abs(rate[3]) - 1.0) > 0.0:
        return None
    yaw0 = math.atan2(x_axis[1], x_axis[0])
    return Crane(form="yaw", wrist=3, yaw0=yaw0, yaw_rate=rate, **common)


def _frames(
    chain: Chain, loaded: LoadedModel, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """At the joints q (nq,): joint origins (nq, 3) m, world axes (nq, 3), the load's centre
    (3,) m and its rotation (3, 3)."""
    model = loaded.model
    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    placement = pin.updateFramePlacement(model, data, loaded.load_frame)
    origins = np.array([data.oMi[k + 1].translation for k in range(chain.nq)])
    axes = np.array([data.oMi[k + 1].rotation @ chain.axes[k] for k in range(chain.nq)])
    return origins, axes, placement.translation.copy(), placement.rotation.copy()
