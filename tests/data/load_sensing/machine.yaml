# Example 5-DOF truck loader crane with a load-sensing circuit (tests' variant).
# The published study this follows gave no dimensions: these are hydrotraj's own,
# chosen to be representative of a loader crane of this size.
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
    type: cylinder
    joint: jib
    base_end: {link: boom, point: [1.70 m, -0.30 m, 0 m]}
    rod_end: {link: jib, point: [0.45 m, -0.10 m, 0 m]}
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
  # Load sensing with post-compensated (flow-sharing) sections, PVG 32 / L90LS class.
  - name: main_pump
    type: load_sensing
    max_flow: 125 L/min
    relief_pressure: 230 bar
    max_power: 45 kW
    eta_total: 0.85
    load_sensing_margin: 20 bar     # pump pressure above the highest moving inlet pressure
    standby_pressure: 25 bar        # no section moving
    feeds: [lift_cylinder, jib_cylinder, rotator_motor]
    sections:
      lift_cylinder:
        compensator: post
        metering_pressure_drop: 12 bar
        # The boom is held on the piston side: lowering it opens this valve.
        counterbalance: {side: piston, pilot_ratio: 3, setting: 280 bar}
      jib_cylinder:
        compensator: post
        metering_pressure_drop: 12 bar
        counterbalance: {side: rod, pilot_ratio: 3, setting: 230 bar}
      rotator_motor: {compensator: post, metering_pressure_drop: 12 bar}
  - name: slew_pump
    type: load_sensing
    max_flow: 30 L/min
    relief_pressure: 230 bar
    max_power: 15 kW
    eta_total: 0.85
    load_sensing_margin: 20 bar
    standby_pressure: 25 bar
    feeds: [slew_motor]
    sections:
      slew_motor: {compensator: post, metering_pressure_drop: 12 bar}
