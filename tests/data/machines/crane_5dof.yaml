# Five joints: slew, boom, jib, a tilt joint and a rotator below it, each driven: the load's
# position, yaw and pitch are all the machine's to choose.
# Test machine for tests/test_machines.py.
name: five-joint crane with tilt and rotator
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
    - name: tilt
      a: 2.5 m
      limits: [-100 deg, 100 deg]
      body: {name: head, mass: 50 kg, com: [0 m, -0.15 m, 0 m], box: [0.2 m, 0.3 m, 0.2 m]}
    - name: rotator
      alpha: 90 deg            # about the head's -y: straight down when the head is level
      d: 0.4 m
      limits: [-90 deg, 90 deg]
      body: {name: rotator_body, mass: 60 kg, com: [0 m, 0 m, 0.2 m], box: [0.3 m, 0.3 m, 0.4 m]}
actuators:
  - {name: slew_motor, type: motor, joint: slew, displacement: 63 cm3/rev, gear_ratio: 45, eta_m: 0.9, eta_v: 0.95}
  - name: lift_cylinder
    type: cylinder
    joint: boom
    base_end: {link: column, point: [0.35 m, 0 m, -1.0 m]}
    rod_end: {link: boom_arm, point: [0.5 m, -0.25 m, 0 m]}
    bore: 110 mm
    rod: 60 mm
    closed_length: 0.9 m
    stroke: 0.7 m
    eta_m: 0.95
  - name: jib_cylinder
    type: cylinder
    joint: jib
    base_end: {link: boom_arm, point: [1.5 m, -0.3 m, 0 m]}
    rod_end: {link: jib_arm, point: [0.4 m, -0.15 m, 0 m]}
    bore: 90 mm
    rod: 50 mm
    closed_length: 1.2 m
    stroke: 0.8 m
    eta_m: 0.95
  - name: tilt_cylinder
    type: cylinder
    joint: tilt
    base_end: {link: jib_arm, point: [1.9 m, 0.2 m, 0 m]}
    rod_end: {link: head, point: [0 m, 0.25 m, 0 m]}
    bore: 63 mm
    rod: 36 mm
    closed_length: 0.40 m
    stroke: 0.25 m
    eta_m: 0.95
  - {name: rotator_motor, type: motor, joint: rotator, displacement: 20 cm3/rev, gear_ratio: 8, eta_m: 0.9, eta_v: 0.95}
pumps:
  - name: main_pump
    max_flow: 140 L/min
    relief_pressure: 230 bar
    max_power: 45 kW
    eta_total: 0.85
    load_sensing_margin: 15 bar
    feeds: [lift_cylinder, jib_cylinder, tilt_cylinder, rotator_motor]
  - name: slew_pump
    displacement: 18 cm3/rev
    speed: 1500 rpm
    eta_v: 0.95
    relief_pressure: 200 bar
    feeds: [slew_motor]
