# Two joints: a slewing column and a vertical telescopic mast on it, the mast pushed up by
# a cylinder along its axis. A jib sticks out of the mast's top at a fixed height.
# Test machine for tests/test_machines.py.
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
    max_flow: 80 L/min
    relief_pressure: 210 bar
    max_power: 25 kW
    eta_total: 0.85
    feeds: [slew_motor, mast_cylinder]
