"""The drawn machine against the kinematics: Pinocchio's forward kinematics, the physics'
cylinder lengths and the task's path points, on the data behind the figures."""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin
import pytest
from matplotlib.figure import Figure

from hydrotraj import api
from hydrotraj.report.machine_drawing import machine_drawing
from hydrotraj.result import Result

DATA = Path(__file__).parents[1] / "data"
MACHINES = DATA / "machines"
CASES = {
    "example 6 s": (lambda: api.load_case(None, None), 6.0),
    "example 10 s": (lambda: api.load_case(None, None), 10.0),
    "four-bar": (
        lambda: api.load_case(DATA / "fourbar" / "machine.yaml", DATA / "fourbar" / "task.yaml"),
        8.0,
    ),
    "prismatic mast": (
        lambda: api.load_case(MACHINES / "mast_2dof.yaml", MACHINES / "mast_2dof_task.yaml"),
        6.0,
    ),
}


class Checked(NamedTuple):
    """A run and the Pinocchio model of its machine (the reference kinematics)."""

    run: Result
    model: pin.Model


def _checked(name: str) -> Checked:
    load, duration = CASES[name]
    case = load()
    return Checked(api.check(case, duration), case.plant.chain.model)


@pytest.fixture(scope="module", params=list(CASES))
def checked(request: pytest.FixtureRequest) -> Checked:
    return _checked(request.param)


def _pinocchio_origins(checked: Checked, sample: int) -> np.ndarray:
    """(nq, 3) joint origins by Pinocchio's forward kinematics at a sample."""
    model = checked.model
    data = model.createData()
    pin.forwardKinematics(model, data, checked.run.q[sample])
    return np.array([data.oMi[k + 1].translation for k in range(model.nq)])


def test_poses_at_the_path_points_and_the_worst_instant(checked: Checked) -> None:
    run = checked.run
    drawing = machine_drawing(run)
    names = [p.label for p in drawing.poses if not p.worst]
    assert names == list(run.trajectory.point_names)
    worst = [p for p in drawing.poses if p.worst]
    if run.verdict.feasible:
        assert worst == []
    else:
        (pose,) = worst
        v = run.verdict.violations[0]
        assert pose.t == pytest.approx(v.t_worst, abs=0.5 / 100)
        assert v.component in pose.label


def test_joints_equal_pinocchio_forward_kinematics(checked: Checked) -> None:
    for pose in machine_drawing(checked.run).poses:
        origins = _pinocchio_origins(checked, pose.sample)
        np.testing.assert_allclose(pose.joints, origins, atol=1e-9)


def test_cylinder_lengths_equal_the_physics(checked: Checked) -> None:
    """|rod end − base end| of each drawn cylinder is the length the pressures were from."""
    run = checked.run
    drawn = 0
    for pose in machine_drawing(run).poses:
        for name, ends in pose.cylinders.items():
            length = run.actuators[name].length
            assert length is not None
            assert np.linalg.norm(ends[1] - ends[0]) == pytest.approx(length[pose.sample], abs=1e-9)
            drawn += 1
    cylinders = [a for a in run.layout.actuators if a.kind in ("cylinder", "cylinder_fourbar")]
    assert drawn == len(cylinders) * len(machine_drawing(run).poses)


def test_load_at_the_task_points(checked: Checked) -> None:
    """Each path point's pose holds the load where the task file puts it (IK tolerance);
    the worst instant's where the load's path is then."""
    run = checked.run
    drawing = machine_drawing(run)
    targets = {t.name: t for t in _task_of(run).targets}
    for pose in drawing.poses:
        if pose.worst:
            np.testing.assert_allclose(pose.load, run.load_position[pose.sample], atol=1e-12)
        elif targets[pose.label].position is not None:
            np.testing.assert_allclose(pose.load, targets[pose.label].position, atol=1e-6)
    np.testing.assert_array_equal(drawing.load_path, run.load_position)


def _task_of(run: Result):
    """The task the run was made for (the case's, by the machine's name)."""
    for load, _ in CASES.values():
        case = load()
        if case.plant.name == run.layout.machine:
            return case.task
    raise LookupError(run.layout.machine)


def _line(fig: Figure, gid: str) -> np.ndarray:
    (line,) = [x for x in fig.axes[0].lines if x.get_gid() == gid]
    return np.column_stack([line.get_xdata(), line.get_ydata()]).astype(float)


def test_figures_plot_the_forward_kinematics() -> None:
    """The lines of the side and top views are the FK points projected by hand: gravity is
    −z in the example, so the top view is (x, y) and the side view is (reach towards the
    load from the slew axis, z)."""
    checked = _checked("example 6 s")
    run = checked.run
    top, side = run.plot("machine_top"), run.plot("machine_side")
    pivot = _pinocchio_origins(checked, 0)[0]
    for pose in machine_drawing(run).poses:
        tag = "worst" if pose.worst else f"pose-{pose.label}"
        origins = _pinocchio_origins(checked, pose.sample)
        np.testing.assert_allclose(_line(top, f"{tag}-joints"), origins[:, :2], atol=1e-9)
        towards = run.load_position[pose.sample, :2] - pivot[:2]
        towards /= np.linalg.norm(towards)
        reach = (origins[:, :2] - pivot[:2]) @ towards
        np.testing.assert_allclose(
            _line(side, f"{tag}-joints"), np.column_stack([reach, origins[:, 2]]), atol=1e-9
        )
    path = _line(top, "load-path")
    np.testing.assert_allclose(path, run.load_position[:, :2], atol=1e-12)


def test_plot_refuses_what_it_cannot_draw() -> None:
    run = _checked("example 6 s").run
    with pytest.raises(ValueError, match="unknown figure 'pressure'"):
        run.plot("pressure")
    with pytest.raises(ValueError, match="'lift_cylinder'"):
        run.plot("drive_vs_time", "main_pump")
    kinds = run.figure_kinds()
    assert ("joint_motion", "boom") in kinds and ("pump_flow", "main_pump") in kinds
    for kind, component in kinds:
        assert isinstance(run.plot(kind, component), Figure)


def test_an_arm_that_does_not_slew_is_seen_in_its_plane(tmp_path: Path) -> None:
    """A one-joint arm about a horizontal axis (base −y) lifted through the vertical to
    120°: the side view is its plane x–z, fixed, and the load behind the pivot has a negative
    reach (folded views would show +1 m)."""
    import yaml

    machine = yaml.safe_load((MACHINES / "arm_1dof.yaml").read_text())
    machine["dh"]["joints"][0]["limits"] = ["-30 deg", "200 deg"]
    task = yaml.safe_load((MACHINES / "arm_1dof_task.yaml").read_text())
    task["path"][1] = {"name": "back", "position": ["-1.0 m", "0 m", f"{3**0.5} m"]}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(machine))
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(task))
    run = api.check(api.load_case(tmp_path / "m.yaml", tmp_path / "t.yaml"), 4.0)
    drawing = machine_drawing(run)
    assert not drawing.slew_axis
    np.testing.assert_allclose(drawing.side_direction, [1.0, 0.0, 0.0], atol=1e-12)
    side = run.plot("machine_side")
    np.testing.assert_allclose(_line(side, "pose-back-load"), [[-1.0, 3**0.5]], atol=1e-6)
    path = _line(side, "load-path")
    np.testing.assert_allclose(path, run.load_position[:, [0, 2]], atol=1e-12)
    assert path[:, 0].min() == pytest.approx(-1.0, abs=1e-6)


def test_hostile_names_cannot_break_out_of_the_3d_view() -> None:
    """A path point named like markup reaches the 3D view's JSON as data: no "<" that could
    close the script or open a comment, and it reads back as it was."""
    import json

    from hydrotraj.case import Case
    from hydrotraj.motion.task import Target, Task
    from hydrotraj.report.viewer3d import viewer_html

    hostile = "<!--<script></script>&"
    case = api.load_case(None, None)
    points = tuple(
        Target(hostile if i == 0 else t.name, t.position, yaw=t.yaw)
        for i, t in enumerate(case.task.targets)
    )
    task = Task("t", points, fractions=case.task.fractions, durations_s=(6.0,),
                branch=case.task.branch)  # fmt: skip
    run = api.check(Case(case.plant, case.params, task), 6.0)
    page = viewer_html(machine_drawing(run), hostile)
    data = page.split('id="machine3d-data">', 1)[1].split("</script>", 1)[0]
    assert "<" not in data and ">" not in data and "&" not in data
    assert json.loads(data)["poses"][0]["label"] == hostile
    assert hostile not in page.split("<script", 1)[0]


def test_a_figure_shows_itself_in_jupyter() -> None:
    """Not attached to pyplot, a figure still has a PNG for Jupyter's display."""
    png = _checked("example 6 s").run.plot("machine_top")._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000


def test_the_fixed_side_plane_faces_the_load(tmp_path: Path) -> None:
    """The same arm about +y (alpha −90°): up × axis points to −x, away from the load, so
    the plane is turned to face it; the view is the same as about −y."""
    import yaml

    machine = yaml.safe_load((MACHINES / "arm_1dof.yaml").read_text())
    machine["dh"]["joints"][0]["alpha"] = "-90 deg"
    machine["dh"]["joints"][0]["limits"] = ["-80 deg", "30 deg"]
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(machine))
    case = api.load_case(tmp_path / "m.yaml", MACHINES / "arm_1dof_task.yaml")
    drawing = machine_drawing(api.check(case, 4.0))
    assert not drawing.slew_axis
    np.testing.assert_allclose(drawing.side_direction, [1.0, 0.0, 0.0], atol=1e-12)
