# Lift a bundle of logs from the ground beside the forwarder onto its load space behind the
# crane: grapple positions and yaws, the extension out at the pick-up and in at the drop.
name: Logs onto the load space
load:
  name: logs
  mass: 350 kg
  com: [0 m, 0 m, 0.75 m]      # below the rotator (its z axis points down)
  box: [2.5 m, 0.6 m, 0.6 m]
path:
  - {name: pick, position: [5.5 m, 3.0 m, 0.2 m], yaw: 60 deg, joints: {extension: 0.8 m}}
  - {name: over, position: [3.5 m, 3.0 m, 2.0 m], yaw: 100 deg}                 # held: 0.8 m
  - {name: drop, position: [-3.5 m, 0.3 m, 2.0 m], yaw: 180 deg, joints: {extension: 0.1 m}}
timing:
  fractions: [0, 0.45, 1]
  durations: [6 s, 10 s]
trajectory:
  profile: cubic-via
ik:
  branch: {tilt: negative}
  redundancy: {extension: hold}
