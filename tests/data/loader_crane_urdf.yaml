# The built-in example crane with its chain from tests/data/loader_crane.urdf (written by hand
# from the DH table) instead of the DH table: the verdicts must be the same.
name: Example crane from URDF
gravity: 9.81 m/s^2
couplings:
- joint: level
  offset: 0 deg
  masters:
    boom: -1
    jib: -1
actuators:
- name: lift_cylinder
  type: cylinder
  joint: boom
  base_end:
    link: slew
    point:
    - 0.40 m
    - 0 m
    - -1.20 m
  rod_end:
    link: boom
    point:
    - 0.40 m
    - -0.30 m
    - 0 m
  bore: 100 mm
  rod: 60 mm
  closed_length: 1.00 m
  stroke: 0.65 m
  eta_m: 0.95
- name: jib_cylinder
  type: cylinder
  joint: jib
  base_end:
    link: boom
    point:
    - 1.70 m
    - -0.30 m
    - 0 m
  rod_end:
    link: jib
    point:
    - 0.45 m
    - -0.10 m
    - 0 m
  bore: 80 mm
  rod: 45 mm
  closed_length: 1.40 m
  stroke: 0.65 m
  eta_m: 0.95
- name: slew_motor
  type: motor
  joint: slew
  displacement: 80 cm3/rev
  gear_ratio: 40
  eta_m: 0.9
  eta_v: 0.95
- name: rotator_motor
  type: motor
  joint: rotator
  displacement: 20 cm3/rev
  gear_ratio: 8
  eta_m: 0.9
  eta_v: 0.95
pumps:
- name: main_pump
  max_flow: 125 L/min
  relief_pressure: 230 bar
  max_power: 45 kW
  eta_total: 0.85
  feeds:
  - lift_cylinder
  - jib_cylinder
  - rotator_motor
- name: slew_pump
  max_flow: 30 L/min
  relief_pressure: 230 bar
  max_power: 15 kW
  eta_total: 0.85
  feeds:
  - slew_motor
urdf:
  file: loader_crane.urdf

