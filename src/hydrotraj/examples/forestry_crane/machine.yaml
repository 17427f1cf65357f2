# Example forestry crane: slew, lift boom, tilt (outer) boom with a telescopic extension,
# and a rotator with the grapple, which hangs level (a coupling keeps it so). The tilt
# cylinder turns the outer boom through a four-bar linkage, as on most forestry cranes, its
# rod end pinned on the rocker 22 mm off the brackets' common pin; the linkage is given as a
# drawing of it gives it: pins, bracket lengths and bracket bodies in the boom's frame at the
# drawn pose. The dimensions are hydrotraj's own, representative of a crane of this size.
name: Example forestry crane with a four-bar tilt linkage
gravity: 9.81 m/s^2

dh:
  convention: modified
  joints:
    - name: slew
      d: 2.2 m
      limits: [-190 deg, 190 deg]
      body: {name: column, mass: 300 kg, com: [0 m, 0 m, -1.0 m], box: [0.4 m, 0.4 m, 2.0 m]}
    - name: lift
      a: 0.25 m
      alpha: 90 deg
      limits: [-25 deg, 80 deg]
      body: {name: boom, mass: 280 kg, com: [1.6 m, -0.05 m, 0 m], box: [3.2 m, 0.3 m, 0.2 m]}
    - name: tilt               # the outer boom: x along it, from the lift boom's tip
      a: 3.2 m
      limits: [-165 deg, -10 deg]
      body: {name: outer_boom, mass: 160 kg, com: [1.3 m, 0 m, 0 m], box: [2.8 m, 0.25 m, 0.2 m]}
    - name: extension          # slides along the outer boom's x axis
      type: prismatic
      axis: x
      limits: [0 m, 1.2 m]
      body: {name: stage, mass: 70 kg, com: [1.6 m, 0 m, 0 m], box: [2.2 m, 0.18 m, 0.15 m]}
    - name: hang               # the grapple's link hangs level: a coupling, below
      a: 2.8 m
      body: {name: link, mass: 20 kg, com: [0 m, -0.2 m, 0 m], box: [0.1 m, 0.4 m, 0.1 m]}
    - name: rotator
      alpha: 90 deg
      d: 0.5 m
      body: {name: grapple, mass: 120 kg, com: [0 m, 0 m, 0.35 m], box: [0.5 m, 0.5 m, 0.7 m]}

couplings:
  - joint: hang
    masters: {lift: -1, tilt: -1}

actuators:
  - name: lift_cylinder
    type: cylinder
    joint: lift
    base_end: {link: slew, point: [0.30 m, 0 m, -1.60 m]}
    rod_end: {link: boom, point: [0.60 m, -0.20 m, 0 m]}
    bore: 110 mm
    rod: 60 mm
    closed_length: 1.20 m
    stroke: 1.00 m
    eta_m: 0.95
  - name: tilt_cylinder
    type: cylinder_fourbar
    joint: tilt
    base_end: {link: boom, point: [1.20 m, -0.25 m, 0 m]}
    linkage:
      drawn_at: 0 deg          # the pins as drawn, with the outer boom in line (tilt 0)
      rocker:                  # pinned to the lift boom
        pivot: {link: boom, point: [2.90 m, -0.12 m, 0 m]}
        length: 0.400 m
        frame: parent          # its body in the boom's frame, as drawn
        body:
          mass: 12 kg
          com: [3.02 m, -0.28 m, 0 m]
          inertia: {ixx: 0.1044 kg m2, iyy: 0.0596 kg m2, izz: 0.162 kg m2, ixy: 0.0768 kg m2}
      coupler:                 # pinned to the outer boom, 0.228 m along it
        pivot: {link: outer_boom, point: [0.228 m, -0.056 m, 0 m]}
        length: 0.480 m
        frame: parent
        body:
          mass: 15 kg
          com: [3.284 m, -0.248 m, 0 m]
          inertia: {ixx: 0.18632 kg m2, iyy: 0.10568 kg m2, izz: 0.29 kg m2, ixy: -0.13824 kg m2}
      pin: {link: boom, point: [3.140 m, -0.440 m, 0 m]}          # the brackets' common pin
      rod_end: {bracket: rocker, link: boom, point: [3.1576 m, -0.4268 m, 0 m]}  # 22 mm off
    bore: 100 mm
    rod: 60 mm
    closed_length: 1.30 m
    stroke: 1.00 m
    eta_m: 0.95
  - name: extension_cylinder
    type: cylinder
    joint: extension
    base_end: {link: outer_boom, point: [0.30 m, 0.10 m, 0 m]}
    rod_end: {link: stage, point: [1.60 m, 0.10 m, 0 m]}     # along the axis: L = 1.3 m + q
    bore: 50 mm
    rod: 30 mm
    closed_length: 1.30 m
    stroke: 1.20 m
    eta_m: 0.95
  - name: slew_motor
    type: motor
    joint: slew
    displacement: 160 cm3/rev
    gear_ratio: 20
    eta_m: 0.9
    eta_v: 0.95
  - name: rotator_motor
    type: motor
    joint: rotator
    displacement: 100 cm3/rev
    gear_ratio: 1
    eta_m: 0.9
    eta_v: 0.95

pumps:
  - name: pump
    max_flow: 140 L/min
    relief_pressure: 210 bar
    max_power: 40 kW
    eta_total: 0.85
    load_sensing_margin: 15 bar
    feeds: [lift_cylinder, tilt_cylinder, extension_cylinder, slew_motor, rotator_motor]
