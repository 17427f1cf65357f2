"""One actuator's chambers as its valve section sees them: inlet and outlet, pressures and flows.

Shared by every circuit type (the energy balance of the ideal circuit uses it too). Per
sample, with v the speed of one cylinder (lever · q̇; for a motor q̇ itself) and F the force
the load needs from one cylinder (drive / (lever · count); for a motor the joint torque):

- the section **moves** where v ≠ 0; its **inlet** (meter-in) side is the piston side when
  extending (v > 0), the rod side when retracting; a motor's inlet is its high side. A_in,
  A_out are the inlet's and the outlet's areas (a motor: both count · D · i / 2π, the joint
  torque per pascal);
- F₀ = F · sign(v) is the force along the motion; the hydraulics supply F_m = F₀ / η_m where
  they drive the load (F₀ > 0) and F_m = F₀ · η_m where the load overruns (F₀ < 0: friction
  then helps to hold it), so friction always dissipates n·|v|·(F_m − F₀) ≥ 0;
- force balance along the motion: p_in A_in − p_out A_out = F_m;
- **inlet pressure** p_in = max(p_t, (F_m + p_t A_out) / A_in, c_cb): driving, the outlet
  is at the return-line pressure p_t and the inlet carries the load; overrunning, the inlet
  cannot fall below p_t (the anti-cavitation check refills it from the return line) and the
  outlet chamber holds the load, its outflow throttled by the metering edge; with a
  counterbalance valve on the **outlet** side, modulating at p_out + ψ p_in = p_setting,
  the balance gives c_cb = (F_m + p_setting A_out) / (A_in + ψ A_out): lowering needs that
  pilot pressure at the inlet whatever the load. (Each piece is affine in F_m, so a bound on
  p_in is a set of linear bounds on the drive.) A counterbalance valve on the inlet side
  passes the inflow through its check valve and changes nothing;
- **outlet pressure**, each regime by its own formula: p_t where the section drives; the
  holding pressure (p_t A_in − F_m) / A_out where the load overruns with the inlet at p_t;
  the valve's equation p_setting − ψ p_in where it modulates. (Each satisfies the force
  balance if the inlet's formulas are right: the energy balance's tests check it.)

A motor has no return-line pressure of its own (its pressure is the difference across it):
p_t = 0 there. Shapes: everything broadcasts; series (..., N) with lever and rate (N,).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotraj.physics.actuators import ActuatorModel, CylinderModel
from hydrotraj.plant.params import CounterbalanceParams


@dataclass(frozen=True)
class Unit:
    """The areas and losses of one actuator, per cylinder (a motor: all its motors at once).

    Attributes:
        a_piston, a_rod: m² (a motor: count · D · i / 2π in m³/rad, both the same).
        p_return: the return line's pressure (Pa; 0 for a motor).
        eta_m: force (torque) efficiency.
        count: cylinders in parallel (1 for a motor, whose count is in its areas).
        motor: True for a motor.
    """

    a_piston: float
    a_rod: float
    p_return: float
    eta_m: float
    count: int
    motor: bool


def unit_of(model: ActuatorModel) -> Unit:
    """The working areas of an actuator model."""
    size = model.size
    if isinstance(model, CylinderModel):
        return Unit(
            size.piston_area_m2, size.annulus_area_m2, size.p_return_pa, size.eta_m, size.count,
            False,
        )  # fmt: skip
    area = size.torque_per_pa / size.eta_m
    return Unit(area, area, 0.0, size.eta_m, 1, True)


@dataclass(frozen=True, eq=False)
class Motion:
    """A section's motion and forces at N samples (see the module docstring).

    Attributes:
        moving: v ≠ 0. extending: v > 0. speed: |v| (m/s or rad/s).
        a_in, a_out: the inlet's and outlet's areas.
        f0: the force along the motion the load needs (N per cylinder, or N·m).
        fm: the force along the motion the hydraulics supply (after friction).
        scale: drive per unit of f0 along the motion's direction: |lever| · count (1 for a
            motor), signed with the rate: drive = f0 · scale.
    """

    moving: np.ndarray
    extending: np.ndarray
    speed: np.ndarray
    a_in: np.ndarray
    a_out: np.ndarray
    f0: np.ndarray
    fm: np.ndarray
    scale: np.ndarray


def motion(unit: Unit, drive: np.ndarray, lever: np.ndarray | None, rate: np.ndarray) -> Motion:
    """The section's motion for (..., N) drives at (N,) levers (None: a motor) and rates (q̇;
    along a path q'(s): only its sign and size per unit path speed matter)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if unit.motor or lever is None:
            v = np.asarray(rate, dtype=float)
            force = np.asarray(drive, dtype=float)
            per_force = np.sign(v)
        else:
            lever = np.asarray(lever, dtype=float)
            v = lever * rate
            force = drive / (lever * unit.count)
            per_force = np.sign(rate) * np.abs(lever) * unit.count
        extending = v > 0
        # Arithmetic rather than np.where: these run for every section of every evaluation.
        ext = extending.astype(float)
        f0 = force * (2.0 * ext - 1.0)
        eta = unit.eta_m
        fm = f0 * (eta + (1.0 / eta - eta) * (f0 > 0))
        spread = unit.a_piston - unit.a_rod
    return Motion(
        moving=v != 0,
        extending=extending,
        speed=np.abs(v),
        a_in=unit.a_rod + spread * ext,
        a_out=unit.a_piston - spread * ext,
        f0=f0,
        fm=fm,
        scale=per_force,
    )


def valve_on_outlet(valve: CounterbalanceParams | None, m: Motion) -> np.ndarray:
    """(N,) True where a counterbalance valve sits on the outlet side of a moving section:
    on the piston side while retracting, on the rod side while extending."""
    if valve is None:
        return np.zeros(np.shape(m.moving), dtype=bool)
    outlet = ~m.extending if valve.side == "piston" else m.extending
    return outlet & m.moving


def inlet_pieces(unit: Unit, m: Motion, valve: CounterbalanceParams | None = None) -> np.ndarray:
    """(3, ..., N) the pressures the inlet may be held at: the return pressure (an
    overrunning load, the outlet holding it), the load's pressure with the outlet at the
    return pressure (driving), and the counterbalance valve's pilot pressure c_cb where it
    sits on the outlet side (−inf elsewhere). The inlet is at the largest of them."""
    p_t = unit.p_return
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        driving = (m.fm + p_t * m.a_out) / m.a_in
        pilot = np.full(np.shape(driving), -np.inf)
        if valve is not None:
            ratio = (m.fm + valve.setting_pa * m.a_out) / (m.a_in + valve.pilot_ratio * m.a_out)
            pilot = np.where(valve_on_outlet(valve, m), ratio, -np.inf)
    return np.stack(np.broadcast_arrays(np.full(np.shape(driving), p_t), driving, pilot))


def inlet_pressure(unit: Unit, m: Motion, valve: CounterbalanceParams | None = None) -> np.ndarray:
    """(..., N) the inlet (meter-in) pressure (Pa) of a moving section: the largest of its
    :func:`inlet_pieces` (computed here without stacking them: this runs for every section
    of every evaluation). Meaningless where the section is at rest (see
    :attr:`Motion.moving`)."""
    p_t = unit.p_return
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        p_in = np.maximum((m.fm + p_t * m.a_out) / m.a_in, p_t)
        if valve is not None:
            pilot = (m.fm + valve.setting_pa * m.a_out) / (m.a_in + valve.pilot_ratio * m.a_out)
            p_in = np.where(valve_on_outlet(valve, m), np.maximum(p_in, pilot), p_in)
    return p_in


def chamber_pressures(
    unit: Unit, m: Motion, valve: CounterbalanceParams
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p_in, p_out, acts), each (..., N): a counterbalanced section's inlet and outlet
    pressures as :func:`inlet_pressure` and :func:`outlet_pressure` give them, and where the
    valve sits on its outlet side, in one pass."""
    p_t = unit.p_return
    acts = valve_on_outlet(valve, m)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        driving = (m.fm + p_t * m.a_out) / m.a_in
        pilot = (m.fm + valve.setting_pa * m.a_out) / (m.a_in + valve.pilot_ratio * m.a_out)
        pilot = np.where(acts, pilot, -np.inf)
        p_in = np.maximum(np.maximum(driving, p_t), pilot)
        holding = (p_t * m.a_in - m.fm) / m.a_out
    # The regimes as :func:`outlet_pressure` orders them (the first largest piece).
    return_floor = (p_t >= driving) & (p_t >= pilot)
    by_valve = ~return_floor & (pilot > driving)
    p_out = np.where(
        return_floor, holding, np.where(by_valve, valve.setting_pa - valve.pilot_ratio * pilot, p_t)
    )
    return p_in, p_out, acts


def outlet_pressure(
    unit: Unit,
    m: Motion,
    valve: CounterbalanceParams | None = None,
    pieces: np.ndarray | None = None,
) -> np.ndarray:
    """(..., N) the outlet chamber's pressure (Pa), each regime by its own formula: the
    return pressure where the section drives the load; the valve's equation
    p_setting − ψ p_in where the counterbalance valve modulates; where the load overruns
    with the inlet at the return pressure, the holding pressure (p_t A_in − F_m) / A_out.
    (The force balance p_in A_in − p_out A_out = F_m then holds in each, which the energy
    balance's tests check.) ``pieces``: the :func:`inlet_pieces`, where already known."""
    pieces = inlet_pieces(unit, m, valve) if pieces is None else pieces
    regime = np.argmax(pieces, axis=0)
    p_t = unit.p_return
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        holding = (p_t * m.a_in - m.fm) / m.a_out
        if valve is not None:
            valve_set = valve.setting_pa - valve.pilot_ratio * pieces[2]
        else:
            valve_set = np.full(np.shape(holding), np.nan)
    return np.where(regime == 1, p_t, np.where(regime == 2, valve_set, holding))


def inverse_friction(limit: np.ndarray, eta_m: float) -> np.ndarray:
    """The force along the motion the load may need (f0) for the hydraulics to supply at most
    (or at least) ``limit`` (fm): fm is f0 / η above 0 and f0 · η below, increasing, so its
    inverse is min(η · limit, limit / η)."""
    return np.minimum(eta_m * limit, limit / eta_m)


def inlet_caps(unit: Unit, m: Motion, valve: CounterbalanceParams | None) -> tuple:
    """The inlet pressure's affine pieces in the force: p_in ≤ cap holds exactly when
    fm ≤ k0 + k1 · cap for every (k0, k1) returned (each (N,)), and p_t ≤ cap. The valve's
    piece is NaN where it does not act."""
    p_t = unit.p_return
    pieces = [(-p_t * m.a_out, m.a_in)]
    if valve is not None:
        acts = valve_on_outlet(valve, m)
        k1 = m.a_in + valve.pilot_ratio * m.a_out
        k0 = -valve.setting_pa * m.a_out
        pieces.append((np.where(acts, k0, np.nan), np.where(acts, k1, np.nan)))
    return tuple(pieces)


def section_band(
    unit: Unit, m: Motion, valve: CounterbalanceParams | None, cap: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (N,) the drives at which a moving section's inlet pressure is within ``cap``
    (Pa): one-sided (an overrunning load needs no inlet pressure); (−inf, inf) at rest; empty
    (inf, −inf) where even the return pressure exceeds ``cap``."""
    limit = np.full(np.shape(m.f0), np.inf)
    for k0, k1 in inlet_caps(unit, m, valve):
        piece = k0 + k1 * cap
        limit = np.where(np.isnan(piece), limit, np.minimum(limit, piece))
    force = inverse_friction(limit, unit.eta_m)
    return drive_limits(m, -np.inf, force, unit.p_return <= cap)


def drive_limits(
    m: Motion,
    f_lo: np.ndarray | float,
    f_hi: np.ndarray | float,
    possible: np.ndarray | bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (N,) the drives from bounds f_lo ≤ f0 ≤ f_hi on the force along the motion:
    the drive is f0 · scale, so a motion that runs the drive's way round turns them round.
    At rest (−inf, inf); where not ``possible``, and moving, empty (inf, −inf)."""
    with np.errstate(invalid="ignore"):
        a, b = f_lo * m.scale, f_hi * m.scale
    lo = np.where(m.scale > 0, a, np.where(m.scale < 0, b, -np.inf))
    hi = np.where(m.scale > 0, b, np.where(m.scale < 0, a, np.inf))
    empty = ~np.asarray(possible) & m.moving
    return np.where(empty, np.inf, lo), np.where(empty, -np.inf, hi)


def section_powers(
    unit: Unit,
    m: Motion,
    valve: CounterbalanceParams | None,
    flow: np.ndarray,
    p_pump: np.ndarray,
    metering_pa: float,
    drive: np.ndarray,
    rate: np.ndarray,
) -> dict[str, np.ndarray]:
    """(N,) powers (W) a moving section receives at the pump's pressure ``p_pump`` with its
    inlet flow ``flow`` (m³/s, leakage included), by term (see
    :data:`hydrotraj.physics.circuits.base.POWER_TERMS`); zero at rest."""
    p_t = unit.p_return
    p_in = inlet_pressure(unit, m, valve)
    p_out = outlet_pressure(unit, m, valve)
    on_valve = valve_on_outlet(valve, m)
    with np.errstate(invalid="ignore", over="ignore"):
        q_in_geo = unit.count * m.a_in * m.speed
        q_out_geo = unit.count * m.a_out * m.speed
        throttled_out = q_out_geo * (p_out - p_t)
        terms = {
            "work": drive * rate,
            "compensator": flow * (p_pump - metering_pa - p_in),
            "metering": flow * metering_pa + np.where(on_valve, 0.0, throttled_out),
            "counterbalance": np.where(on_valve, throttled_out, 0.0),
            "return": q_out_geo * p_t,
            "leakage": (flow - q_in_geo) * p_in,
            "friction": unit.count * m.speed * (m.fm - m.f0),
        }
    return {term: np.where(m.moving, value, 0.0) for term, value in terms.items()}


def directions(rate: np.ndarray, accel: np.ndarray | None = None) -> np.ndarray:
    """(2, N) a joint's direction of motion just after (row 0) and just before (row 1) each of
    N samples: sign(rate) where it moves; where it rests for an instant only (rate 0, accel
    not: it starts, turns or stops there) sign(accel) after it (none after the last sample)
    and −sign(accel) before it (none before the first), so that the one-sided limits of a
    moving section's pressure count at that instant; 0 where it rests.

    Along a motion ``rate`` is q̇ and ``accel`` q̈; along a path q'(s) and q''(s) (both keep
    their signs under any forward time law), so the samples of a motion, its uniformly
    scaled copies and its path all say the same."""
    rate = np.asarray(rate, dtype=float)
    moving = np.sign(rate)
    still = rate == 0
    if accel is None or not still.any():
        return np.stack([moving, moving])
    turning = np.sign(accel) * still
    after, before = moving + turning, moving - turning
    if still[..., -1:].all():
        after[..., -1] = 0.0
    if still[..., :1].all():
        before[..., 0] = 0.0
    return np.stack([after, before])


def ways(direction: np.ndarray) -> list[np.ndarray]:
    """The (N,) directions to judge a section's pressures in, from its (2, N) direction: just
    after each sample, and just before where that differs (an instant of rest between two
    motions, or the motion's end); a second only where some sample needs it."""
    after, before = np.asarray(direction[0]), np.asarray(direction[1])
    differ = after != before
    if not differ.any():
        return [after]
    first = np.where(after != 0, after, before)
    second = np.where(differ & (after != 0) & (before != 0), before, 0.0)
    return [first, second] if second.any() else [first]
