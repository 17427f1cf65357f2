# One joint: a boom on a horizontal pivot, turned by a geared hydraulic motor.
# Test machine for tests/test_machines.py (numbers checked by hand there).
name: one-joint arm
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: boom
      alpha: 90 deg            # the pivot axis is horizontal (base -y): q lifts the arm
      limits: [-30 deg, 80 deg]
      body: {name: arm, mass: 120 kg, com: [1.0 m, 0 m, 0 m], box: [2.0 m, 0.2 m, 0.2 m]}
actuators:
  - name: boom_motor
    type: motor
    joint: boom
    displacement: 80 cm3/rev
    gear_ratio: 50
    eta_m: 0.9
    eta_v: 0.95
pumps:
  - name: pump
    max_flow: 60 L/min
    relief_pressure: 200 bar
    max_power: 20 kW
    eta_total: 0.85
    feeds: [boom_motor]
