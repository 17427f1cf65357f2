# Raise a 1 t load by 0.8 m while slewing 90 deg, at constant speed between two blends
# (trapezoidal): the flows are constant in the cruise. Then lower it back (B -> C).
name: raise, slew, lower
load:
  name: pallet
  mass: 1000 kg
  com: [1.2 m, 0 m, 0 m]
  box: [1.0 m, 0.8 m, 0.8 m]
path:
  - {name: A, joints: {slew: 0 deg, mast: 0.2 m}}
  - {name: B, joints: {slew: 90 deg, mast: 1.0 m}}
timing:
  times: [0 s, 8 s]
trajectory:
  profile: trapezoidal
  sample_rate: 100 Hz
