"""The 3D view of the HTML report: a three.js scene of the machine playing its motion.

The page stays self-contained: three.js (the npm package ``three`` at a pinned version,
:data:`THREE_VERSION`: its ``build/three.min.js`` and ``examples/js/controls/
OrbitControls.js``, shipped in ``report/vendor/`` with its licence, their sha256 checked
when read) is inlined with the scene's script, the drawing's points go into the page as
JSON, nothing is fetched. The scene: the ground (the base frame's level) with a grid, the
machine's base, its links and joints as solids, its cylinders, the load as its box, the
load's path, the machine at each path point and at the worst instant (red) as outlines;
orbit, zoom and pan (OrbitControls), labels at the path points and the worst instant, a
time slider that plays the motion (``ANIMATION_FRAMES`` instants) with the worst instant
marked on it. Where the browser has no WebGL the script draws the former wire sketch on a
2D canvas instead (:data:`SKETCH`).

Points are sent in a z-up frame (east, north, up: see
:func:`~hydrotraj.report.machine_drawing.horizontal_basis`), so the script needs no
knowledge of the machine's gravity.
"""

from __future__ import annotations

import hashlib
import json
from functools import cache
from importlib import resources

import numpy as np

from hydrotraj.report.machine_drawing import MachineDrawing, Pose, horizontal_basis, z_up
from hydrotraj.text import html_text, printable

MAX_PATH_POINTS = 400
"""The load's path is thinned to about this many points for the page."""
THREE_VERSION = "0.147.0"
"""The three.js release inlined (the last with the UMD build and examples/js)."""
VENDORED = {
    f"three-{THREE_VERSION}.min.js": (
        "f34446bf875b5fb0dcd93819ffe1d9e182d46634ee855f5d904c6c4ac7cdbc95"
    ),
    f"OrbitControls-{THREE_VERSION}.js": (
        "b4c6e53f98538535b11fd6655627d47fb5877b3ad972568bff0a7026c4b6d5c4"
    ),
}
"""The vendored files and the sha256 of each, as in the npm package three@0.147.0."""


@cache
def three_js() -> str:
    """three.js and its OrbitControls, as the page inlines them.

    Raises:
        RuntimeError: a vendored file that is not the pinned release's (its sha256 differs).
    """
    folder = resources.files("hydrotraj").joinpath("report/vendor")
    texts = []
    for name, digest in VENDORED.items():
        raw = folder.joinpath(name).read_bytes()
        if hashlib.sha256(raw).hexdigest() != digest:
            raise RuntimeError(f"report/vendor/{name} is not three.js {THREE_VERSION}'s")
        texts.append(raw.decode("utf-8"))
    return "\n".join(texts)


def viewer_data(
    drawing: MachineDrawing,
    frames: tuple[Pose, ...] = (),
    load_box: tuple[float, float, float] | None = None,
) -> dict:
    """The drawing as plain lists in the z-up frame, rounded to 0.1 mm: the path, the poses
    at the path points and the worst instant, and the ``frames`` the slider plays (their
    instant, links, cylinders, joints, the load and its axes); the load's box (m)."""
    east, north = horizontal_basis(drawing.up)
    frame = np.vstack([east, north, drawing.up])

    def points(values: np.ndarray) -> list:
        return np.round(np.atleast_2d(values) @ frame.T, 4).tolist()

    def axes(pose: Pose) -> list | None:
        if pose.load_axes is None:
            return None
        return np.round(frame @ pose.load_axes, 6).T.tolist()  # its x, y, z axes

    step = max(1, len(drawing.load_path) // MAX_PATH_POINTS)
    path = np.vstack([drawing.load_path[::step], drawing.load_path[-1:]])
    worst = next((p for p in drawing.poses if p.worst), None)
    return {
        "axes": ["x", "y", "z"] if z_up(drawing.up) else ["east", "north", "up"],
        "path": points(path),
        "poses": [
            {
                "label": printable(pose.label),  # drawn as text
                "worst": pose.worst,
                "links": [points(segment) for segment in pose.links],
                "cylinders": [points(ends) for ends in pose.cylinders.values()],
                "joints": points(pose.joints),
                "load": points(pose.load)[0],
            }
            for pose in drawing.poses
        ],
        "frames": [
            {
                "t": round(pose.t, 4),
                "links": [points(segment) for segment in pose.links],
                "cylinders": [points(ends) for ends in pose.cylinders.values()],
                "joints": points(pose.joints),
                "load": points(pose.load)[0],
                "load_axes": axes(pose),
            }
            for pose in frames
        ],
        "load_box": None if load_box is None else [float(v) for v in load_box],
        "worst_t": None if worst is None else round(worst.t, 4),
    }


def viewer_html(
    drawing: MachineDrawing,
    caption: str,
    frames: tuple[Pose, ...] = (),
    load_box: tuple[float, float, float] | None = None,
) -> str:
    """The 3D view: a figure holding the canvas, its labels, the time slider, its data and
    one script (three.js, OrbitControls and the scene)."""
    data = json.dumps(viewer_data(drawing, frames, load_box), separators=(",", ":"))
    # JSON inside a script element: no "</script>" may close it early and no "<!--" open a
    # comment that swallows the page; as \u escapes the characters mean the same to JSON.
    data = data.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    slider = ""
    if frames:
        slider = (
            '<div class="player"><button type="button" id="machine3d-play">play</button>'
            f'<span class="track"><input type="range" id="machine3d-time" min="0" '
            f'max="{len(frames) - 1}" value="0" step="1" aria-label="time">'
            '<span class="worst-mark" id="machine3d-mark" hidden></span></span>'
            '<span id="machine3d-clock">t = 0.00 s</span>'
            '<button type="button" id="machine3d-worst" hidden>worst instant</button></div>'
        )
    return (
        '<figure class="viewer"><figcaption>'
        f"{html_text(caption)}</figcaption>"
        '<div class="scene scroll"><canvas id="machine3d" tabindex="0" '
        'aria-label="3D view of the machine: drag to turn"></canvas>'
        '<div class="labels" id="machine3d-labels"></div></div>'
        f"{slider}"
        '<p class="note">Drag to turn, the wheel (or a pinch) to zoom, the right button (or '
        "shift and drag, or the arrow keys) to pan; double-click to reset. Grey: the machine "
        "at the path points; red: at the worst instant; orange: cylinders; blue: the load's "
        "path; the slider plays the motion.</p>"
        f'<script type="application/json" id="machine3d-data">{data}</script>'
        f"<script>{three_js()}\n{SKETCH}\n{SCENE}\n</script></figure>"
    )


SKETCH = r"""
function hydrotrajSketch(canvas, data) {
  "use strict";
  var ctx = canvas.getContext("2d");
  var all = data.path.slice();
  data.poses.forEach(function (p) {
    p.links.forEach(function (s) { all.push(s[0], s[1]); });
    all.push(p.load);
  });
  var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  all.forEach(function (p) {
    for (var i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], p[i]); hi[i] = Math.max(hi[i], p[i]); }
  });
  var centre = [0, 1, 2].map(function (i) { return (lo[i] + hi[i]) / 2; });
  var radius = Math.max(1e-6, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
  var start = { yaw: -0.9, pitch: 0.35 };
  var view = { yaw: start.yaw, pitch: start.pitch };

  function project(p, scale, w, h) {
    var x = p[0] - centre[0], y = p[1] - centre[1], z = p[2] - centre[2];
    var cy = Math.cos(view.yaw), sy = Math.sin(view.yaw);
    var x1 = cy * x - sy * y, y1 = sy * x + cy * y;
    var cp = Math.cos(view.pitch), sp = Math.sin(view.pitch);
    var z2 = sp * y1 + cp * z;
    return [w / 2 + scale * x1, h / 2 - scale * z2];
  }

  function line(points, scale, w, h, colour, width, dash) {
    ctx.beginPath();
    points.forEach(function (p, i) {
      var s = project(p, scale, w, h);
      if (i === 0) { ctx.moveTo(s[0], s[1]); } else { ctx.lineTo(s[0], s[1]); }
    });
    ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash || []);
    ctx.stroke();
  }

  function draw() {
    var ratio = window.devicePixelRatio || 1;
    var w = canvas.clientWidth, h = canvas.clientHeight;
    canvas.width = Math.round(w * ratio); canvas.height = Math.round(h * ratio);
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, w, h);
    var scale = 0.45 * Math.min(w, h) / radius;
    var axis = radius * 0.25, o = [0, 0, 0];
    var axes = [
      [data.axes[0], [axis, 0, 0], "#c62828"], [data.axes[1], [0, axis, 0], "#2e7d32"],
      [data.axes[2], [0, 0, axis], "#1565c0"]
    ];
    axes.forEach(function (a) {
        line([o, a[1]], scale, w, h, a[2], 1.5);
        var s = project(a[1], scale, w, h);
        ctx.fillStyle = a[2]; ctx.font = "12px sans-serif"; ctx.fillText(a[0], s[0] + 3, s[1] - 3);
      });
    line(data.path, scale, w, h, "#1f5fa8", 2);
    data.poses.forEach(function (p) {
      var colour = p.worst ? "#c62828" : "#777777";
      p.links.forEach(function (s) { line(s, scale, w, h, colour, p.worst ? 3.5 : 2.5); });
      p.cylinders.forEach(function (s) { line(s, scale, w, h, "#e08a00", 2); });
      var s = project(p.load, scale, w, h);
      ctx.setLineDash([]); ctx.strokeStyle = colour; ctx.lineWidth = 2;
      ctx.strokeRect(s[0] - 5, s[1] - 5, 10, 10);
      ctx.fillStyle = colour; ctx.font = "12px sans-serif";
      ctx.fillText(p.worst ? "worst" : p.label, s[0] + 8, s[1] - 8);
    });
  }

  var dragging = null;
  canvas.addEventListener("pointerdown", function (e) {
    dragging = { x: e.clientX, y: e.clientY };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", function (e) {
    if (!dragging) { return; }
    view.yaw += (e.clientX - dragging.x) * 0.01;
    view.pitch = Math.max(-1.55, Math.min(1.55, view.pitch + (e.clientY - dragging.y) * 0.01));
    dragging = { x: e.clientX, y: e.clientY };
    draw();
  });
  canvas.addEventListener("pointerup", function () { dragging = null; });
  canvas.addEventListener("dblclick", function () {
    view.yaw = start.yaw; view.pitch = start.pitch; draw();
  });
  canvas.addEventListener("keydown", function (e) {
    var turns = {
      ArrowLeft: [-0.1, 0], ArrowRight: [0.1, 0], ArrowUp: [0, -0.1], ArrowDown: [0, 0.1]
    };
    var turn = turns[e.key];
    if (!turn) { return; }
    e.preventDefault();
    view.yaw += turn[0];
    view.pitch = Math.max(-1.55, Math.min(1.55, view.pitch + turn[1]));
    draw();
  });
  window.addEventListener("resize", draw);
  draw();
}
"""


SCENE = r"""
(function () {
  "use strict";
  var canvas = document.getElementById("machine3d");
  var data = JSON.parse(document.getElementById("machine3d-data").textContent);
  var labels = document.getElementById("machine3d-labels");
  function hasWebGL() {
    try {
      var probe = document.createElement("canvas");
      return !!(window.THREE && (probe.getContext("webgl2") || probe.getContext("webgl")));
    } catch (e) { return false; }
  }
  if (!hasWebGL()) { hydrotrajSketch(canvas, data); return; }
  var T = window.THREE;
  var renderer = new T.WebGLRenderer({ canvas: canvas, antialias: true,
                                       preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  var scene = new T.Scene();
  scene.background = new T.Color(0xffffff);
  var camera = new T.PerspectiveCamera(38, 1, 0.02, 1000);
  camera.up.set(0, 0, 1);
  function v(p) { return new T.Vector3(p[0], p[1], p[2]); }

  // The extent of everything drawn: the camera looks at its middle from outside it.
  var box = new T.Box3();
  data.path.forEach(function (p) { box.expandByPoint(v(p)); });
  data.poses.concat(data.frames).forEach(function (pose) {
    pose.links.forEach(function (s) { box.expandByPoint(v(s[0])); box.expandByPoint(v(s[1])); });
  });
  box.expandByPoint(new T.Vector3(0, 0, 0));
  var centre = box.getCenter(new T.Vector3());
  var radius = Math.max(0.5, box.getSize(new T.Vector3()).length() / 2);
  var away = new T.Vector3(1.1, -1.7, 0.9).normalize().multiplyScalar(radius * 2.7);
  var home = centre.clone().add(away);
  camera.position.copy(home);
  var controls = new T.OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.listenToKeyEvents(canvas);
  controls.update();

  scene.add(new T.AmbientLight(0xffffff, 0.6));
  var sun = new T.DirectionalLight(0xffffff, 0.75);
  sun.position.set(centre.x + radius * 2, centre.y - radius * 3, centre.z + radius * 4);
  scene.add(sun);

  // The ground at the base's level, a grid on it, and the machine's base.
  var span = Math.ceil(radius * 2.4);
  var grid = new T.GridHelper(span * 2, span * 2, 0x9e9e9e, 0xdddddd);
  grid.rotation.x = Math.PI / 2;
  grid.position.set(Math.round(centre.x), Math.round(centre.y), 0);
  scene.add(grid);
  var ground = new T.Mesh(new T.PlaneGeometry(span * 2, span * 2),
    new T.MeshLambertMaterial({ color: 0xd7ccc8, transparent: true, opacity: 0.35,
                                side: T.DoubleSide }));
  ground.position.set(Math.round(centre.x), Math.round(centre.y), -0.002);
  scene.add(ground);
  var base = new T.Mesh(new T.BoxGeometry(0.9, 0.9, 0.25),
                        new T.MeshLambertMaterial({ color: 0x424242 }));
  base.position.set(0, 0, 0.125);
  scene.add(base);

  function line(points, colour, opacity) {
    var geometry = new T.BufferGeometry().setFromPoints(points.map(v));
    var material = new T.LineBasicMaterial({ color: colour, transparent: opacity < 1,
                                             opacity: opacity });
    return new T.Line(geometry, material);
  }
  scene.add(line(data.path, 0x1f5fa8, 1));
  data.poses.forEach(function (pose) {
    var colour = pose.worst ? 0xc62828 : 0x9e9e9e;
    pose.links.forEach(function (s) { scene.add(line(s, colour, pose.worst ? 1 : 0.8)); });
    pose.cylinders.forEach(function (s) { scene.add(line(s, 0xe08a00, 0.7)); });
  });

  // The moving machine: solids placed from the frame's points.
  var up = new T.Vector3(0, 1, 0);
  function rod(radiusM, colour) {
    var mesh = new T.Mesh(new T.CylinderGeometry(radiusM, radiusM, 1, 16),
                          new T.MeshLambertMaterial({ color: colour }));
    scene.add(mesh);
    return mesh;
  }
  function place(mesh, a, b) {
    var from = v(a), to = v(b), along = to.clone().sub(from), length = along.length();
    mesh.visible = length > 1e-6;
    if (!mesh.visible) { return; }
    mesh.position.copy(from).add(to).multiplyScalar(0.5);
    mesh.quaternion.setFromUnitVectors(up, along.divideScalar(length));
    mesh.scale.set(1, length, 1);
  }
  var first = data.frames[0] || data.poses[0];
  var linkMeshes = first.links.map(function () { return rod(0.07, 0x8d8d8d); });
  var cylinderMeshes = first.cylinders.map(function () { return rod(0.04, 0xe08a00); });
  var jointMeshes = first.joints.map(function () {
    var ball = new T.Mesh(new T.SphereGeometry(0.09, 16, 12),
                          new T.MeshLambertMaterial({ color: 0x37474f }));
    scene.add(ball);
    return ball;
  });
  var size = data.load_box || [0.25, 0.25, 0.25];
  var load = new T.Mesh(new T.BoxGeometry(size[0], size[1], size[2]),
    new T.MeshLambertMaterial({ color: 0x1f5fa8, transparent: true, opacity: 0.55 }));
  scene.add(load);
  function show(pose) {
    pose.links.forEach(function (s, k) {
      if (linkMeshes[k]) { place(linkMeshes[k], s[0], s[1]); }
    });
    pose.cylinders.forEach(function (s, k) {
      if (cylinderMeshes[k]) { place(cylinderMeshes[k], s[0], s[1]); }
    });
    pose.joints.forEach(function (p, k) {
      if (jointMeshes[k]) { jointMeshes[k].position.copy(v(p)); }
    });
    load.position.copy(v(pose.load));
    if (pose.load_axes) {
      var m = new T.Matrix4().makeBasis(v(pose.load_axes[0]), v(pose.load_axes[1]),
                                        v(pose.load_axes[2]));
      load.quaternion.setFromRotationMatrix(m);
    }
  }

  // Labels: the path points, the worst instant, the axes, placed where they project.
  var tags = [];
  function tag(text, where, css) {
    var el = document.createElement("span");
    el.textContent = text;
    el.className = "tag " + (css || "");
    labels.appendChild(el);
    tags.push({ el: el, at: v(where) });
  }
  data.poses.forEach(function (pose) { tag(pose.worst ? "worst" : pose.label, pose.load,
                                           pose.worst ? "worst" : ""); });
  var reach = radius * 0.35;
  tag(data.axes[0], [reach, 0, 0], "axis");
  tag(data.axes[1], [0, reach, 0], "axis");
  tag(data.axes[2], [0, 0, reach], "axis");
  scene.add(line([[0, 0, 0], [reach, 0, 0]], 0xc62828, 1));
  scene.add(line([[0, 0, 0], [0, reach, 0]], 0x2e7d32, 1));
  scene.add(line([[0, 0, 0], [0, 0, reach]], 0x1565c0, 1));

  function render() {
    var w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
    renderer.render(scene, camera);
    tags.forEach(function (t) {
      var p = t.at.clone().project(camera);
      var inside = p.z < 1 && Math.abs(p.x) < 1 && Math.abs(p.y) < 1;
      t.el.style.display = inside ? "" : "none";
      t.el.style.left = ((p.x + 1) / 2 * w) + "px";
      t.el.style.top = ((1 - p.y) / 2 * h) + "px";
    });
  }
  controls.addEventListener("change", render);
  canvas.addEventListener("dblclick", function () {
    camera.position.copy(home); controls.target.copy(centre); controls.update(); render();
  });
  window.addEventListener("resize", render);

  // The time slider: the motion played in real time, the worst instant marked on it.
  var slider = document.getElementById("machine3d-time");
  var clock = document.getElementById("machine3d-clock");
  var play = document.getElementById("machine3d-play");
  var jump = document.getElementById("machine3d-worst");
  var mark = document.getElementById("machine3d-mark");
  function frameAt(k) {
    var pose = data.frames[k];
    show(pose);
    clock.textContent = "t = " + pose.t.toFixed(2) + " s";
    render();
  }
  if (slider && data.frames.length) {
    var last = data.frames[data.frames.length - 1].t;
    slider.addEventListener("input", function () { frameAt(+slider.value); });
    var playing = null;
    play.addEventListener("click", function () {
      if (playing) {
        cancelAnimationFrame(playing); playing = null; play.textContent = "play"; return;
      }
      var k0 = +slider.value >= data.frames.length - 1 ? 0 : +slider.value;
      var t0 = performance.now() / 1000 - data.frames[k0].t;
      play.textContent = "pause";
      function step() {
        var t = performance.now() / 1000 - t0, k = +slider.value;
        while (k < data.frames.length - 1 && data.frames[k + 1].t <= t) { k++; }
        slider.value = k; frameAt(k);
        if (k >= data.frames.length - 1) { playing = null; play.textContent = "play"; return; }
        playing = requestAnimationFrame(step);
      }
      playing = requestAnimationFrame(step);
    });
    if (data.worst_t !== null && last > 0) {
      var nearest = 0;
      data.frames.forEach(function (f, k) {
        if (Math.abs(f.t - data.worst_t) < Math.abs(data.frames[nearest].t - data.worst_t)) {
          nearest = k;
        }
      });
      jump.hidden = false;
      jump.textContent = "worst instant (" + data.worst_t.toFixed(2) + " s)";
      jump.addEventListener("click", function () { slider.value = nearest; frameAt(nearest); });
      mark.hidden = false;
      mark.style.left = (100 * data.worst_t / last).toFixed(2) + "%";
    }
    frameAt(0);
  } else {
    show(first);
    render();
  }
})();
"""
