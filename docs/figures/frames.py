"""Draw docs/figures/frames.svg: the example crane's frames, centres of mass and pins.

Run from the project root: ``python docs/figures/frames.py``. Everything drawn comes from the
built example (Pinocchio's placements of its joint frames), so the figure shows the
conventions the code uses, not a sketch of them.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from hydrotraj.files import build, examples, schema
from hydrotraj.files.reading import parse_yaml

POSE_DEG = {"slew": 0.0, "boom": 30.0, "jib": -60.0, "rotator": 0.0}
LABEL_OFFSETS = {"slew": (-30, 8), "boom": (8, -14)}  # points, where labels would overlap
AXIS = 0.45  # drawn length of the frame axes, m


def _side(point: np.ndarray) -> tuple[float, float]:
    """The side view: base x to the right, base z up."""
    return float(point[0]), float(point[2])


def _draw_frame(
    ax: Axes, placement: pin.SE3, label: str, offset: tuple[int, int] = (8, -12)
) -> None:
    origin = placement.translation
    ox, oz = _side(origin)
    for column, colour, size in ((0, "tab:red", 15), (2, "tab:blue", 10)):
        dx, dz = _side(placement.rotation[:, column] * AXIS)
        if np.hypot(dx, dz) < 0.2 * AXIS:  # pointing out of (or into) the page
            # Base y points into the page of this side view.
            into = placement.rotation[1, column] > 0
            ax.plot(ox, oz, marker="o", ms=size, mfc="none", mec=colour, mew=1.4)
            ax.plot(ox, oz, marker="x" if into else ".", ms=size / 2, color=colour)
        else:
            ax.update_datalim([(ox + dx, oz + dz)])  # keep the arrow's tip in view
            ax.annotate(
                "", (ox + dx, oz + dz), (ox, oz),
                arrowprops={"arrowstyle": "->", "color": colour, "lw": 1.4},
            )  # fmt: skip
    ax.annotate(label, (ox, oz), offset, textcoords="offset points", fontsize=8)


def draw(path: Path) -> None:
    case = build.load_case(None, None)
    plant = case.plant
    chain = plant.chain
    spec = schema.machine_from_dict(
        parse_yaml(examples.example_text("machine.yaml"), "machine.yaml"), "machine.yaml"
    )
    independent = np.radians([POSE_DEG[name] for name in plant.independent_names])
    q = plant.coupling.full(independent[None, :])[0]
    loaded = plant.loaded_model(case.params.load)
    data = loaded.model.createData()
    pin.forwardKinematics(loaded.model, data, q)
    pin.updateFramePlacements(loaded.model, data)

    fig = Figure(figsize=(8.0, 5.5))
    ax = fig.subplots()
    links = [data.oMi[0].translation] + [data.oMi[j + 1].translation for j in range(chain.nq)]
    ax.plot(*zip(*(_side(p) for p in links), strict=True), color="0.6", lw=3, zorder=0)
    _draw_frame(ax, data.oMi[0], "base")
    for j, name in enumerate(chain.joint_names):
        placement = data.oMi[j + 1]
        _draw_frame(ax, placement, name, LABEL_OFFSETS.get(name, (8, -12)))
        com = placement.act(chain.model.inertias[j + 1].lever)
        ax.plot(*_side(com), "o", color="black", ms=5, label="centre of mass" if j == 0 else None)
    for actuator in spec.actuators:
        if actuator.type != "cylinder":
            continue
        ends = []
        for end in (actuator.base_end, actuator.rod_end):
            link = chain.links[end.link]
            frame = data.oMi[link.joint + 1] if link.joint >= 0 else data.oMi[0]
            ends.append(_side(frame.act(link.placement.act(np.array(end.point)))))
        ax.plot(*zip(*ends, strict=True), color="tab:green", lw=2.5)
        first = actuator is spec.actuators[0]
        ax.plot(
            *zip(*ends, strict=True), "o", mfc="white", mec="tab:green", ms=6,
            label="cylinder pins" if first else None,
        )  # fmt: skip
        ax.annotate(actuator.name, ends[1], (4, 4), textcoords="offset points", fontsize=7)
    load = data.oMf[loaded.load_frame].translation
    ax.plot(*_side(load), "s", color="black", ms=7, label="load centre of mass")
    ax.annotate("load", _side(load), (6, -4), textcoords="offset points", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("base x (m)")
    ax.set_ylabel("base z (m)")
    ax.set_title("Example crane from the side: frame x red, z blue (⊙ out of the page, ⊗ in)")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    # Fixed ids and no date: the same model draws the same file.
    with matplotlib.rc_context({"svg.hashsalt": "hydrotraj"}):
        fig.savefig(path, metadata={"Date": None})


if __name__ == "__main__":
    draw(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("frames.svg"))
