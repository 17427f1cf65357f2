# Carry a pallet from S, far out with the extension out 1.2 m, via M to E with it drawn in.
# Each point gives the load's position and yaw, as the operator sees them; the extension
# is given where it changes (S, E) and held as it was where it is not (M).
name: Pallet S-M-E with the extension
load:
  name: pallet
  mass: 500 kg
  com: [0 m, 0 m, 0.9 m]       # in the rotator frame, whose z axis points down
  box: [1.2 m, 0.8 m, 1.0 m]
path:
  - {name: S, position: [7.0 m, -2.0 m, -0.8 m], yaw: 0 deg, joints: {extension: 1.2 m}}
  - {name: M, position: [5.0 m, 0.5 m, 1.8 m], yaw: 45 deg}         # extension held: 1.2 m
  - {name: E, position: [2.0 m, 3.2 m, 1.0 m], yaw: 90 deg, joints: {extension: 0.2 m}}
timing:
  fractions: [0, 0.4, 1]
  durations: [8 s, 12 s]
trajectory:
  profile: cubic-via
  sample_rate: 200 Hz
ik:
  branch: {jib: negative}      # knuckle folded down
  redundancy: {extension: hold}   # where a point does not give it, as at the point before
