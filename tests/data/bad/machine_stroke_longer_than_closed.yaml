name: base machine
gravity: 9.81 m/s^2
dh:
  convention: modified
  joints:
    - name: slew
      d: 1.0 m
      limits: [-180 deg, 180 deg]
      body: {name: column, mass: 100 kg, com: [0 m, 0 m, -0.5 m], box: [0.3 m, 0.3 m, 1.0 m]}
    - name: boom
      a: 0.2 m
      alpha: 90 deg
      limits: [-10 deg, 80 deg]
      body: {name: arm, mass: 50 kg, com: [1 m, 0 m, 0 m], box: [2 m, 0.2 m, 0.2 m]}
    - name: level
      a: 2.0 m
      body: {name: head, mass: 10 kg, com: [0 m, -0.1 m, 0 m], box: [0.1 m, 0.2 m, 0.1 m]}
couplings:
  - joint: level
    masters: {boom: -1}
actuators:
  - name: lift
    type: cylinder
    joint: boom
    base_end: {link: slew, point: [0.3 m, 0 m, -0.8 m]}
    rod_end: {link: arm, point: [0.5 m, -0.2 m, 0 m]}
    bore: 100 mm
    rod: 60 mm
    closed_length: 0.8 m
    stroke: 1.3 m
    eta_m: 0.95
  - name: slew_motor
    type: motor
    joint: slew
    displacement: 80 cm3/rev
    gear_ratio: 40
    eta_v: 0.95
pumps:
  - name: pump
    max_flow: 100 L/min
    relief_pressure: 230 bar
    max_power: 30 kW
    feeds: [lift, slew_motor]
