# Raise a 1 t load hanging 1.2 m out from the mast axis by 0.8 m while slewing 90 deg.
name: raise and slew
load:
  name: pallet
  mass: 1000 kg
  com: [1.2 m, 0 m, 0 m]
  box: [1.0 m, 0.8 m, 0.8 m]
path:
  - {name: A, position: [1.2 m, 0 m, 1.7 m]}     # slew 0, mast 0.2 m: 1 + 0.5 + 0.2
  - {name: B, position: [0 m, 1.2 m, 2.5 m]}     # slew 90 deg, mast 1.0 m
timing:
  times: [0 s, 8 s]
trajectory:
  profile: quintic
  sample_rate: 100 Hz
