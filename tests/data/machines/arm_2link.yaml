# Two links in a vertical plane (a shoulder and an elbow, 1.5 m each), both turned by motors.
# The elbow bends both ways, so most points have two solutions inside the limits.
# Test machine for tests/motion/test_path_points.py.
name: planar two-link arm
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: boom
      alpha: 90 deg            # horizontal axis: x = 1.5 (cos b + cos(b + j)), z = 1.5 (sin b + sin(b + j))
      limits: [-30 deg, 120 deg]
      body: {name: upper, mass: 40 kg, com: [0.75 m, 0 m, 0 m], box: [1.5 m, 0.1 m, 0.1 m]}
    - name: jib
      a: 1.5 m
      limits: [-150 deg, 150 deg]
      body: {name: lower, mass: 30 kg, com: [0.75 m, 0 m, 0 m], box: [1.5 m, 0.1 m, 0.1 m]}
actuators:
  - {name: boom_motor, type: motor, joint: boom, displacement: 40 cm3/rev, gear_ratio: 30, eta_m: 0.9}
  - {name: jib_motor, type: motor, joint: jib, displacement: 20 cm3/rev, gear_ratio: 30, eta_m: 0.9}
pumps:
  - {name: pump, max_flow: 60 L/min, relief_pressure: 200 bar, feeds: [boom_motor, jib_motor]}
