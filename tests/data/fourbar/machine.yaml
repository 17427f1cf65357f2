# The example loader crane (src/hydrotraj/examples/loader_crane/machine.yaml) with its jib
# cylinder driving the jib through a four-bar linkage: a rocker pinned to the boom, a coupler
# pinned to the jib, and the rod end on their common pin. tests/physics/test_fourbar.py reads
# this file's numbers into its own reference model; keep every quantity in m, mm, kg or deg.
name: Example 5-DOF truck loader crane
gravity: 9.81 m/s^2          # along -z of the base frame (z up)

dh:
  convention: modified       # Craig: a and alpha belong to the previous link
  joints:
    - name: slew
      a: 0 m
      alpha: 0 deg
      d: 2.0 m
      limits: [-180 deg, 180 deg]
      body: {name: column, mass: 350 kg, com: [0.1 m, 0 m, -1.0 m], box: [0.5 m, 0.5 m, 2.0 m]}
    - name: boom
      a: 0.3 m
      alpha: 90 deg
      d: 0 m
      limits: [-10 deg, 85 deg]
      body: {name: boom, mass: 400 kg, com: [1.75 m, 0.1 m, 0 m], box: [3.5 m, 0.35 m, 0.3 m]}
    - name: jib
      a: 3.5 m
      alpha: 0 deg
      d: 0 m
      limits: [-165 deg, 0 deg]
      body: {name: jib, mass: 250 kg, com: [1.5 m, 0 m, 0 m], box: [3.0 m, 0.3 m, 0.25 m]}
    - name: level
      a: 3.0 m
      alpha: 0 deg
      d: 0 m
      body: {name: level_link, mass: 60 kg, com: [0 m, -0.3 m, 0 m], box: [0.15 m, 0.6 m, 0.15 m]}
    - name: rotator
      a: 0 m
      alpha: 90 deg
      d: 0.6 m
      body: {name: rotator, mass: 100 kg, com: [0 m, 0 m, 0.3 m], box: [0.3 m, 0.3 m, 0.6 m]}

couplings:
  # The pantograph keeps the rotator axis vertical: level = -(boom + jib).
  - joint: level
    offset: 0 deg
    masters: {boom: -1, jib: -1}

actuators:
  - name: lift_cylinder
    type: cylinder
    joint: boom
    base_end: {link: slew, point: [0.40 m, 0 m, -1.20 m]}
    rod_end: {link: boom, point: [0.40 m, -0.30 m, 0 m]}
    bore: 100 mm
    rod: 60 mm
    closed_length: 1.00 m
    stroke: 0.65 m
    eta_m: 0.95
  - name: jib_cylinder
    type: cylinder_fourbar
    joint: jib
    base_end: {link: boom, point: [1.70 m, -0.30 m, 0 m]}
    linkage:
      rocker:
        pivot: {link: boom, point: [3.20 m, -0.10 m, 0 m]}
        body: {mass: 15 kg, com: [0.2 m, 0 m, 0 m], box: [0.4 m, 0.08 m, 0.08 m]}
      coupler:
        pivot: {link: jib, point: [0.20 m, 0.10 m, 0 m]}
        body: {mass: 20 kg, com: [0.25 m, 0 m, 0 m], box: [0.5 m, 0.08 m, 0.08 m]}
      pin: {link: boom, point: [3.504 m, -0.360 m, 0 m]}
      drawn_at: 0 deg
    bore: 80 mm
    rod: 45 mm
    closed_length: 1.15 m
    stroke: 0.70 m
    eta_m: 0.95
  - name: slew_motor
    type: motor
    joint: slew
    displacement: 80 cm3/rev
    gear_ratio: 40
    eta_m: 0.90
    eta_v: 0.95
  - name: rotator_motor
    type: motor
    joint: rotator
    displacement: 20 cm3/rev
    gear_ratio: 8
    eta_m: 0.90
    eta_v: 0.95

pumps:
  - name: main_pump
    max_flow: 125 L/min
    relief_pressure: 230 bar
    max_power: 45 kW
    eta_total: 0.85
    feeds: [lift_cylinder, jib_cylinder, rotator_motor]
  - name: slew_pump
    max_flow: 30 L/min
    relief_pressure: 230 bar
    max_power: 15 kW
    eta_total: 0.85
    feeds: [slew_motor]
