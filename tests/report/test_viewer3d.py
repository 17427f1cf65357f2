"""The 3D view's data and its library: three.js as released on npm (three@0.147.0, the
sha256 of its build/three.min.js and examples/js/controls/OrbitControls.js), the frames
the slider plays with the load's axes a rotation, the worst instant among them."""

from __future__ import annotations

import hashlib
from importlib import resources

import numpy as np

from hydrotraj import api
from hydrotraj.report.machine_drawing import ANIMATION_FRAMES, animation, machine_drawing
from hydrotraj.report.viewer3d import three_js, viewer_data

NPM_SHA256 = {
    "three-0.147.0.min.js": "f34446bf875b5fb0dcd93819ffe1d9e182d46634ee855f5d904c6c4ac7cdbc95",
    "OrbitControls-0.147.0.js": "b4c6e53f98538535b11fd6655627d47fb5877b3ad972568bff0a7026c4b6d5c4",
}
"""sha256sum of the two files of the npm tarball three-0.147.0.tgz, taken when vendored."""


def test_the_vendored_library_is_the_npm_release():
    folder = resources.files("hydrotraj").joinpath("report/vendor")
    for name, digest in NPM_SHA256.items():
        assert hashlib.sha256(folder.joinpath(name).read_bytes()).hexdigest() == digest
    assert "MIT" in folder.joinpath("LICENSE-three.txt").read_text()
    text = three_js()
    assert 'const e="147"' in text and "class OrbitControls" in text  # its REVISION
    assert "</script" not in text.lower() and "<!--" not in text


def test_the_frames_play_the_whole_run_with_the_worst_instant():
    run = api.check(api.load_case(None, None), 6.0, shortest=False)
    frames = animation(run)
    assert len(frames) == ANIMATION_FRAMES
    assert frames[0].t == 0.0 and frames[-1].t == run.t[-1]
    for pose in frames:
        axes = pose.load_axes
        np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(pose.load, run.load_position[pose.sample], atol=1e-12)
    data = viewer_data(machine_drawing(run), frames, run.params.load.box_m)
    assert len(data["frames"]) == ANIMATION_FRAMES and data["load_box"] == [1.2, 0.8, 1.0]
    assert data["worst_t"] == round(run.verdict.violations[0].t_worst, 4)
    # The load hangs from the rotator, whose z axis points down: the box's z is -z.
    np.testing.assert_allclose(data["frames"][0]["load_axes"][2], [0, 0, -1], atol=1e-9)
