# The slewing telescopic mast of tests/data/machines/mast_2dof.yaml on a load-sensing pump:
# two sections, the slew motor's and the mast cylinder's (lever arm 1: its flow is A_p q̇).
# Test machine for tests/physics/circuits/test_load_sensing.py and tests/test_achieved.py.
name: slewing telescopic mast
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: slew
      d: 1.0 m
      limits: [-180 deg, 180 deg]
      body: {name: column, mass: 200 kg, com: [0 m, 0 m, -0.5 m], box: [0.4 m, 0.4 m, 1.0 m]}
    - name: mast
      type: prismatic
      offset: 0.5 m            # d = q + 0.5 m along the column's vertical axis
      limits: [0 m, 1.5 m]
      body: {name: tube, mass: 80 kg, com: [0.3 m, 0 m, 0.2 m], box: [0.8 m, 0.2 m, 1.2 m]}
actuators:
  - name: slew_motor
    type: motor
    joint: slew
    displacement: 50 cm3/rev
    gear_ratio: 60
    eta_m: 0.92
    eta_v: 0.96
  - name: mast_cylinder
    type: cylinder
    joint: mast
    base_end: {link: column, point: [0.2 m, 0 m, -0.6 m]}
    rod_end: {link: tube, point: [0.2 m, 0 m, 0 m]}    # 1.1 m + q above the base end
    bore: 80 mm
    rod: 50 mm
    closed_length: 1.2 m
    stroke: 1.1 m
    eta_m: 0.95
    eta_v: 0.98
pumps:
  - name: pump
    type: load_sensing
    max_flow: 80 L/min
    relief_pressure: 210 bar
    max_power: 25 kW
    eta_total: 0.85
    load_sensing_margin: 18 bar
    standby_pressure: 22 bar
    feeds: [slew_motor, mast_cylinder]
    sections:
      slew_motor: {compensator: post, metering_pressure_drop: 10 bar}
      mast_cylinder:
        compensator: post
        metering_pressure_drop: 10 bar
        counterbalance: {side: piston, pilot_ratio: 4, setting: 200 bar}
