# Three joints: slew, boom and jib; no rotator, so the load's yaw is the slew's.
# Test machine for tests/test_machines.py and tests/motion/test_path_points.py.
name: three-joint knuckle crane
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: slew
      d: 1.5 m
      limits: [-180 deg, 180 deg]
      body: {name: column, mass: 250 kg, com: [0 m, 0 m, -0.7 m], box: [0.4 m, 0.4 m, 1.5 m]}
    - name: boom
      a: 0.2 m
      alpha: 90 deg
      limits: [-20 deg, 80 deg]
      body: {name: boom_arm, mass: 300 kg, com: [1.5 m, 0.05 m, 0 m], box: [3.0 m, 0.3 m, 0.3 m]}
    - name: jib
      a: 3.0 m
      limits: [-160 deg, 0 deg]
      body: {name: jib_arm, mass: 150 kg, com: [1.25 m, 0 m, 0 m], box: [2.5 m, 0.25 m, 0.25 m]}
actuators:
  - name: slew_motor
    type: motor
    joint: slew
    displacement: 63 cm3/rev
    gear_ratio: 45
    eta_m: 0.9
    eta_v: 0.95
  - name: lift_cylinder
    type: cylinder
    joint: boom
    base_end: {link: column, point: [0.35 m, 0 m, -1.0 m]}
    rod_end: {link: boom_arm, point: [0.5 m, -0.25 m, 0 m]}
    bore: 100 mm
    rod: 60 mm
    closed_length: 0.9 m
    stroke: 0.7 m
    eta_m: 0.95
  - name: jib_cylinder
    type: cylinder
    joint: jib
    base_end: {link: boom_arm, point: [1.5 m, -0.3 m, 0 m]}
    rod_end: {link: jib_arm, point: [0.4 m, -0.15 m, 0 m]}
    bore: 80 mm
    rod: 45 mm
    closed_length: 1.2 m
    stroke: 0.8 m
    eta_m: 0.95
pumps:
  - name: pump
    max_flow: 120 L/min
    relief_pressure: 230 bar
    max_power: 40 kW
    eta_total: 0.85
    feeds: [slew_motor, lift_cylinder, jib_cylinder]
