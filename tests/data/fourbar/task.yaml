# Carry a pallet unit from S via M to E, as in the study: 6 s and 10 s.
name: Pallet S-M-E
load:
  name: pallet
  mass: 800 kg
  com: [0 m, 0 m, 0.9 m]       # in the rotator frame, whose z axis points down
  box: [1.2 m, 0.8 m, 1.0 m]
path:
  - {name: S, position: [5.5 m, -2.0 m, -0.8 m], yaw: 0 deg}
  - {name: M, position: [3.8 m, 0.5 m, 2.4 m], yaw: 45 deg}
  - {name: E, position: [2.0 m, 3.2 m, 1.0 m], yaw: 90 deg}
timing:
  fractions: [0, 0.4, 1]       # M is reached at 40 % of the total duration
  durations: [6 s, 10 s]
trajectory:
  profile: cubic-via
  sample_rate: 200 Hz
ik:
  branch: {jib: negative}      # knuckle folded down
