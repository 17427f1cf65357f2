"""The report figures of the example crane: one PNG per expected figure, each a real image."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest

from hydrotraj import api
from hydrotraj.report.figures import render_figures
from hydrotraj.result import Result

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
MIN_PNG_BYTES = 10_000
"""A real plot at 8 x 4.5 in and 110 dpi is tens of kB; an empty canvas is a few kB."""
EXPECTED_SIZE_PX = (880, 495)
"""8 x 4.5 in at 110 dpi."""
TALL_SIZE_PX = {
    "machine_side": (880, 605),
    "machine_top": (880, 605),
    "load_point_motion": (880, 605),
    "machine_energy": (880, 528),
}
"""8 x 5.5 in: the machine's views and the load's two panels; 8 x 4.8 in: the energy's
bars."""
JOINT_MOTION_PX = (880, 770)
"""8 x 7 in: a joint's three panels."""


@pytest.fixture(scope="module")
def runs() -> dict[float, Result]:
    """The built-in example at 6 s (infeasible) and 10 s (feasible)."""
    case = api.load_case(None, None)
    return {duration: api.check(case, duration) for duration in (6.0, 10.0)}


def _png_size(data: bytes) -> tuple[int, int]:
    """(width, height) in pixels from the IHDR chunk."""
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def _expected_names(run: Result) -> set[str]:
    layout = run.layout
    names = {f"{what}.png" for what in TALL_SIZE_PX}
    names |= {f"joint_{joint}_motion.png" for joint in layout.independent_names}
    for act in layout.actuators:
        names |= {f"{act.name}_drive_time.png", f"{act.name}_drive_angle.png"}
    for pump in layout.pumps:
        names |= {f"{pump.name}_{what}.png" for what in ("flow", "pressure", "power")}
    return names


def _expected_size(run: Result, name: str) -> tuple[int, int]:
    what = name.removesuffix(".png")
    if what in TALL_SIZE_PX:
        return TALL_SIZE_PX[what]
    if what.removeprefix("joint_").removesuffix("_motion") in run.layout.independent_names:
        return JOINT_MOTION_PX
    return EXPECTED_SIZE_PX


@pytest.mark.parametrize("duration", [6.0, 10.0])
def test_every_figure_is_a_png(runs: dict[float, Result], tmp_path: Path, duration: float) -> None:
    run = runs[duration]
    written = render_figures(run, tmp_path)
    layout = run.layout
    # With pumps, the energy of the cycle.
    figures = 4 + len(layout.independent_names) + 2 * len(layout.actuators) + 3 * len(layout.pumps)
    assert len(written) == figures
    assert {name for _, name in written} == _expected_names(run)
    assert {p.name for p in tmp_path.iterdir()} == _expected_names(run)
    for title, name in written:
        data = (tmp_path / name).read_bytes()
        assert data.startswith(PNG_MAGIC), name
        assert len(data) > MIN_PNG_BYTES, name
        assert _png_size(data) == _expected_size(run, name), name
        assert f"T = {duration:g} s" in title


def test_titles_say_exceeded_where_the_verdict_does(
    runs: dict[float, Result], tmp_path: Path
) -> None:
    titles = dict((name, title) for title, name in render_figures(runs[6.0], tmp_path))
    assert "EXCEEDED" in titles["lift_cylinder_drive_time.png"]
    assert "EXCEEDED" in titles["main_pump_flow.png"]
    assert "EXCEEDED" in titles["main_pump_power.png"]
    assert "OK" in titles["jib_cylinder_drive_time.png"]
    assert "OK" in titles["slew_pump_flow.png"]
    feasible = render_figures(runs[10.0], tmp_path / "10s")
    assert all("EXCEEDED" not in title for title, _ in feasible)


def test_no_figure_stays_open(runs: dict[float, Result], tmp_path: Path) -> None:
    """The module draws on stand-alone figures: pyplot holds none of them afterwards."""
    import matplotlib.pyplot as plt

    before = set(plt.get_fignums())
    render_figures(runs[6.0], tmp_path)
    assert set(plt.get_fignums()) == before


def test_figures_whose_names_meet_keep_their_own_files(runs: dict[float, Result]) -> None:
    """Names made safe for files can meet (``a b`` and ``a_b``): the second figure gets a
    numbered name, so no PNG is written over another."""
    from hydrotraj.report.figures import Drawn, _unique_name

    figure = runs[6.0].plot("machine_top")
    taken = {"a_b_flow.png", "a_b_flow_2.png"}
    drawn = _unique_name(Drawn(figure, "a b: flow", "a_b_flow.png"), taken)
    assert drawn.file_name == "a_b_flow_3.png" and drawn.title == "a b: flow"
    assert _unique_name(drawn, set()).file_name == drawn.file_name
