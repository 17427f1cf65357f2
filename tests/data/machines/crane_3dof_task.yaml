name: three points
load:
  name: crate
  mass: 300 kg
  com: [2.5 m, 0 m, 0 m]       # at the jib tip, on the jib's axis
  box: [0.6 m, 0.6 m, 0.6 m]
path:
  - {name: S, position: [4.0 m, -1.5 m, 0.5 m]}
  - {name: M, position: [3.0 m, 1.0 m, 3.0 m]}
  - {name: E, position: [1.5 m, 3.5 m, 1.5 m]}
timing:
  fractions: [0, 0.5, 1]
  durations: [8 s]
trajectory:
  profile: cubic-via
  sample_rate: 100 Hz
ik:
  branch: {jib: negative}
