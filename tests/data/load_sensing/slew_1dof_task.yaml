# Slew a 500 kg load at 4 m by 90 deg in 3 s.
name: slew 90 deg
load:
  name: weight
  mass: 500 kg
  com: [4.0 m, 0 m, 0 m]
  box: [0.5 m, 0.5 m, 0.5 m]
path:
  - {name: A, joints: {slew: 0 deg}}
  - {name: B, joints: {slew: 90 deg}}
timing:
  times: [0 s, 3 s]
trajectory:
  profile: cubic-via
  sample_rate: 200 Hz
