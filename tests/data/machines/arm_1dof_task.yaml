# Lift a 150 kg load at 2 m from the pivot from horizontal to 60 deg.
name: lift 60 deg
load:
  name: weight
  mass: 150 kg
  com: [2.0 m, 0 m, 0 m]
  box: [0.4 m, 0.4 m, 0.4 m]
path:
  - {name: low, position: [2.0 m, 0 m, 0 m]}
  - {name: high, position: [1.0 m, 0 m, 1.7320508075688772 m]}   # 2 m (cos 60, 0, sin 60)
timing:
  fractions: [0, 1]
  durations: [1.5 s, 4 s]
trajectory:
  profile: cubic-via
  sample_rate: 100 Hz
