# One slewing joint about the vertical axis, turned by a geared motor on a load-sensing pump:
# gravity does not load it, only inertia. Test machine for tests/optimal/test_least_energy.py
# (its least-energy motion has a closed form).
name: slewing arm
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: slew
      limits: [-180 deg, 180 deg]
      body: {name: arm, mass: 500 kg, com: [2.0 m, 0 m, 0 m], box: [4.0 m, 0.3 m, 0.3 m]}
actuators:
  - name: slew_motor
    type: motor
    joint: slew
    displacement: 100 cm3/rev
    gear_ratio: 60
    eta_m: 0.9
    eta_v: 0.95
pumps:
  - name: pump
    type: load_sensing
    max_flow: 200 L/min
    relief_pressure: 200 bar
    eta_total: 0.85
    load_sensing_margin: 10 bar
    standby_pressure: 15 bar
    feeds: [slew_motor]
    sections:
      slew_motor: {compensator: post, metering_pressure_drop: 6 bar}
