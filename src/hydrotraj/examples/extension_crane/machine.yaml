# Example 6-joint loader crane with a telescopic extension in its jib.
# The built-in example crane (examples/loader_crane) with its jib made of an outer tube and
# an inner stage that slides out of it by up to 1.6 m, pushed by a cylinder inside the jib.
# The dimensions are hydrotraj's own, representative of a loader crane of this size.
name: Example loader crane with a telescopic extension
gravity: 9.81 m/s^2          # along -z of the base frame (z up)

dh:
  convention: modified       # Craig: a and alpha belong to the previous link
  joints:
    - name: slew
      d: 2.0 m
      limits: [-180 deg, 180 deg]
      body: {name: column, mass: 350 kg, com: [0.1 m, 0 m, -1.0 m], box: [0.5 m, 0.5 m, 2.0 m]}
    - name: boom
      a: 0.3 m
      alpha: 90 deg
      limits: [-10 deg, 85 deg]
      body: {name: boom, mass: 400 kg, com: [1.75 m, 0.1 m, 0 m], box: [3.5 m, 0.35 m, 0.3 m]}
    - name: jib                # the outer tube; its x axis points along the jib
      a: 3.5 m
      limits: [-165 deg, 0 deg]
      body: {name: jib, mass: 200 kg, com: [1.4 m, 0 m, 0 m], box: [3.0 m, 0.3 m, 0.25 m]}
    - name: extension          # the inner stage: slides q along the jib's x axis
      type: prismatic
      axis: x
      limits: [0 m, 1.6 m]
      max_speed: 0.4 m/s
      body: {name: stage, mass: 110 kg, com: [1.9 m, 0 m, 0 m], box: [2.4 m, 0.22 m, 0.18 m]}
    - name: level              # at the stage's tip: 3.0 m along it
      a: 3.0 m
      body: {name: level_link, mass: 60 kg, com: [0 m, -0.3 m, 0 m], box: [0.15 m, 0.6 m, 0.15 m]}
    - name: rotator
      alpha: 90 deg
      d: 0.6 m
      body: {name: rotator, mass: 100 kg, com: [0 m, 0 m, 0.3 m], box: [0.3 m, 0.3 m, 0.6 m]}

couplings:
  # The pantograph keeps the rotator axis vertical: level = -(boom + jib).
  - joint: level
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
  - name: extension_cylinder   # along the extension's axis: both pins at y = 0.12 m, z = 0
    type: cylinder
    joint: extension
    base_end: {link: jib, point: [0.20 m, 0.12 m, 0 m]}     # on the outer tube
    rod_end: {link: stage, point: [1.90 m, 0.12 m, 0 m]}    # on the stage: L = 1.7 m + q
    bore: 63 mm
    rod: 40 mm
    closed_length: 1.70 m
    stroke: 1.60 m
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
    feeds: [lift_cylinder, jib_cylinder, extension_cylinder, rotator_motor]
  - name: slew_pump
    max_flow: 30 L/min
    relief_pressure: 230 bar
    max_power: 15 kW
    eta_total: 0.85
    feeds: [slew_motor]
