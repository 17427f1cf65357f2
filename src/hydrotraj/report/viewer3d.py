"""A small 3D view of the machine for the HTML report: a canvas turned with the mouse.

The page stays self-contained: the drawing's points go into the page as JSON, the script
that projects and draws them is inlined below (about 100 lines, no library), nothing is
fetched. Points are sent in a z-up frame (east, north, up: see
:func:`~hydrotraj.report.machine_drawing.horizontal_basis`), so the script needs no
knowledge of the machine's gravity.
"""

from __future__ import annotations

import json

import numpy as np

from hydrotraj.report.machine_drawing import MachineDrawing, horizontal_basis, z_up
from hydrotraj.text import html_text, printable

MAX_PATH_POINTS = 400
"""The load's path is thinned to about this many points for the page."""


def viewer_data(drawing: MachineDrawing) -> dict:
    """The drawing as plain lists in the z-up frame, rounded to 0.1 mm."""
    east, north = horizontal_basis(drawing.up)
    frame = np.vstack([east, north, drawing.up])

    def points(values: np.ndarray) -> list:
        return np.round(np.atleast_2d(values) @ frame.T, 4).tolist()

    step = max(1, len(drawing.load_path) // MAX_PATH_POINTS)
    path = np.vstack([drawing.load_path[::step], drawing.load_path[-1:]])
    return {
        "axes": ["x", "y", "z"] if z_up(drawing.up) else ["east", "north", "up"],
        "path": points(path),
        "poses": [
            {
                "label": printable(pose.label),  # drawn as text on the canvas
                "worst": pose.worst,
                "links": [points(segment) for segment in pose.links],
                "cylinders": [points(ends) for ends in pose.cylinders.values()],
                "joints": points(pose.joints),
                "load": points(pose.load)[0],
            }
            for pose in drawing.poses
        ],
    }


def viewer_html(drawing: MachineDrawing, caption: str) -> str:
    """The 3D view: a figure holding the canvas, its data and its script."""
    data = json.dumps(viewer_data(drawing), separators=(",", ":"))
    # JSON inside a script element: no "</script>" may close it early and no "<!--" open a
    # comment that swallows the page; as \u escapes the characters mean the same to JSON.
    data = data.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    return (
        '<figure class="viewer"><figcaption>'
        f"{html_text(caption)}</figcaption>"
        '<canvas id="machine3d" tabindex="0" aria-label="3D view of the machine: drag to turn">'
        "</canvas>"
        '<p class="note">Drag (or use the arrow keys) to turn; double-click to reset. Grey: the '
        "machine at the path points; red: at the worst instant; orange: cylinders; blue: the "
        "load's path.</p>"
        f'<script type="application/json" id="machine3d-data">{data}</script>'
        f"<script>{SCRIPT}</script></figure>"
    )


SCRIPT = r"""
(function () {
  "use strict";
  var canvas = document.getElementById("machine3d");
  var data = JSON.parse(document.getElementById("machine3d-data").textContent);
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
})();
"""
