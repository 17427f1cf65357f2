"""What a saturated load-sensing pump does, against hand computations and an independent
integration of the sections' flows.

The mast (tests/data/load_sensing/mast_2dof.yaml) slews 90° and raises its 1 t load 0.8 m in
8 s on a trapezoidal profile: blends of 8/3 s (velocities linear in time), a cruise of 8/3 s
at constant speed. Its two sections' flows are, by hand, D i ω / (2π η_v) for the slew motor
and A_p v / η_v for the mast cylinder (lever arm 1); the pump is given 2/3 of their sum in
the cruise, so the demand is 150 % of it there.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from load_sensing_cases import mast_case
from scipy.integrate import quad, solve_ivp

from hydrotraj import api

T, BLEND = 8.0, 8.0 / 3
SLEW_SPEED = (math.pi / 2) / (T - BLEND)  # rad/s in the cruise
MAST_SPEED = 0.8 / (T - BLEND)  # m/s
SLEW_PER_RAD = 50e-6 * 60 / (2 * math.pi) / 0.96  # m³ per rad of the slew joint
MAST_PER_M = math.pi * 0.08**2 / 4 / 0.98  # m³ per m of the mast
SLEW_FLOW = SLEW_PER_RAD * SLEW_SPEED
MAST_FLOW = MAST_PER_M * MAST_SPEED
CAPACITY = 2.0 / 3.0 * (SLEW_FLOW + MAST_FLOW)


def _profile(tau: float) -> float:
    """The trapezoidal profile's speed as a fraction of its cruise speed at instant tau."""
    return max(0.0, min(tau / BLEND, 1.0, (T - tau) / BLEND))


def _case(compensator: str):
    return mast_case(compensator, max_flow=f"{CAPACITY * 6e4!r} L/min")


def test_flow_sharing_at_150_percent_is_two_thirds_speed_on_the_same_path() -> None:
    run = api.check(_case("post"), T, shortest=False)
    t = run.t
    cruise = (t > BLEND + 0.02) & (t < T - BLEND - 0.02)
    # The demand by hand in the cruise, and 150 % of the pump there.
    np.testing.assert_allclose(run.actuators["slew_motor"].flow[cruise], SLEW_FLOW, rtol=1e-9)
    np.testing.assert_allclose(run.actuators["mast_cylinder"].flow[cruise], MAST_FLOW, rtol=1e-9)
    assert run.pumps["pump"].flow[cruise] / CAPACITY == pytest.approx(1.5, rel=1e-9)
    achieved = run.achieved
    assert achieved is not None and achieved.mode == "flow sharing"
    # Exactly 2/3 of the commanded speed in the cruise: the achieved time runs 1.5 times
    # the commanded there, every joint alike (the path is kept).
    step = np.diff(t)
    inner = cruise[1:] & cruise[:-1] & (step > 0)
    rate = np.diff(achieved.t)[inner] / step[inner]
    np.testing.assert_allclose(rate, 1.5, rtol=1e-9)
    np.testing.assert_array_equal(achieved.path_deviation, 0.0)
    np.testing.assert_array_equal(achieved.load_position, run.load_position)

    # By hand: in each blend the demand rises linearly to 150 %, above 100 % from 2/3 of the
    # blend on: ∫ (1.5 τ/t_b − 1) dτ over it is t_b/12; in the cruise 0.5 t_c more.
    by_hand = T + 2 * BLEND / 12 + 0.5 * (T - 2 * BLEND)

    # Independently, ∫ ds / ṡ over the path with ṡ = (1/T) min(1, Q_max / Q(s)).
    def dt_ds(s: float) -> float:
        demand = (SLEW_FLOW + MAST_FLOW) * _profile(s * T)
        return T / min(1.0, CAPACITY / demand) if demand > 0 else T

    integrated, _ = quad(
        dt_ds, 0.0, 1.0, points=[1 / 3 * 2 / 3, 1 / 3, 2 / 3, 1 - 2 / 9], limit=200
    )
    assert integrated == pytest.approx(by_hand, rel=1e-9)
    # The trapezoid rule over the 100 Hz samples, with the kinks between samples: 1e-5 s.
    assert achieved.duration_s == pytest.approx(by_hand, abs=1e-5)
    assert achieved.point_delays["B"] == pytest.approx(by_hand - T, abs=1e-5)
    assert achieved.to_dict()["duration_s"] == achieved.duration_s


def test_priority_starves_the_most_loaded_section_and_it_lags() -> None:
    case = _case("pre")
    run = api.check(case, T, shortest=False)
    t = run.t
    cruise = (t > BLEND + 0.02) & (t < T - BLEND - 0.02)
    circuit = run.circuit("pump")
    sections = run.state.sections()
    names = list(circuit.feeds)
    inlet = np.array(
        [
            circuit.section_pressure(s.model, s.drive, s.demand.lever, s.direction)
            for s in (sections[n] for n in names)
        ]
    )
    flows = np.array([sections[n].demand.flow for n in names])
    share = circuit.shares(flows, inlet)
    mast, slew = names.index("mast_cylinder"), names.index("slew_motor")
    # The mast lifts 1 t: its inlet pressure is the highest; it gets what the slew leaves.
    assert np.all(inlet[mast][cruise] > inlet[slew][cruise])
    np.testing.assert_allclose(share[slew][cruise], 1.0)
    np.testing.assert_allclose(share[mast][cruise], (CAPACITY - SLEW_FLOW) / MAST_FLOW, rtol=1e-9)

    achieved = run.achieved
    assert achieved is not None and achieved.mode == "priority"

    # Independently: each joint advances along its commanded motion at the share of its
    # flow it gets (hand flows; the slew first, the mast the rest).
    def rates(_t: float, tau: np.ndarray) -> list[float]:
        slew_q = SLEW_FLOW * _profile(tau[0]) if tau[0] < T else 0.0
        mast_q = MAST_FLOW * _profile(tau[1]) if tau[1] < T else 0.0
        slew_share = 1.0 if slew_q <= CAPACITY else CAPACITY / slew_q
        left = max(CAPACITY - slew_q * slew_share, 0.0)
        mast_share = 1.0 if mast_q <= left else left / mast_q
        return [slew_share if tau[0] < T else 0.0, mast_share if tau[1] < T else 0.0]

    def arrived(_t: float, tau: np.ndarray) -> float:
        return tau[1] - T + 1e-9

    arrived.terminal = True
    reference = solve_ivp(
        rates, (0.0, 3 * T), [0.0, 0.0], max_step=1e-3, events=arrived, rtol=1e-10, atol=1e-10
    )
    finish = float(reference.t_events[0][0])
    # The product's explicit Euler steps half the 10 ms sample spacing.
    assert achieved.duration_s == pytest.approx(finish, abs=0.01)
    assert achieved.duration_s > T + 1.0  # the mast lags by more than a second
    column = case.plant.independent_names.index("mast")
    for instant in (3.0, 5.0, 7.0, 9.0):
        expected = np.interp(instant, reference.t, reference.y[1])
        got = np.interp(instant, achieved.t, achieved.progress[:, column])
        assert got == pytest.approx(expected, abs=0.01)
    # The slew is never held back.
    slew_col = case.plant.independent_names.index("slew")
    np.testing.assert_allclose(achieved.progress[:, slew_col], np.minimum(achieved.t, T), atol=1e-9)

    # The load leaves its path: by hand the load point is (1.2 cos θ, 1.2 sin θ, 1.5 + z)
    # with θ and z each at its own progress; its distance from the commanded path (a helix,
    # sampled finely here) is what the product reports.
    def point(theta: np.ndarray, z: np.ndarray) -> np.ndarray:
        return np.column_stack([1.2 * np.cos(theta), 1.2 * np.sin(theta), 1.5 + z])

    def travelled(tau: np.ndarray) -> np.ndarray:
        """Fraction of the trapezoid's travel done at instant tau (by hand)."""
        tau = np.clip(tau, 0.0, T)
        ramp = 0.5 * np.minimum(tau, BLEND) ** 2 / BLEND
        cruise_part = np.clip(tau - BLEND, 0.0, T - 2 * BLEND)
        down = np.clip(tau - (T - BLEND), 0.0, BLEND)
        braking = down - 0.5 * down**2 / BLEND
        return (ramp + cruise_part + braking) / (T - BLEND)

    theta = math.pi / 2 * travelled(achieved.progress[:, slew_col])
    z = 0.2 + 0.8 * travelled(achieved.progress[:, column])
    hand = point(theta, z)
    np.testing.assert_allclose(achieved.load_position, hand, atol=1e-9)
    f = travelled(np.linspace(0.0, T, 200_001))
    helix = point(math.pi / 2 * f, 0.2 + 0.8 * f)
    distance = np.array([np.min(np.linalg.norm(helix - p, axis=1)) for p in hand[::20]])
    np.testing.assert_allclose(achieved.path_deviation[::20], distance, atol=2e-4)
    assert achieved.max_deviation_m > 0.1
