# Joint-space path points: six joints, more than a position, a yaw and a pitch can fix.
name: raise, reach and turn
load: {name: bundle, mass: 300 kg, com: [0 m, 0 m, 0.6 m], box: [1.0 m, 0.6 m, 0.6 m]}
path:
  - {name: A, joints: {slew: -30 deg, mast: 0.1 m, boom: 20 deg, jib: -100 deg, tilt: 80 deg, rotator: 0 deg}}
  - {name: B, joints: {slew: 20 deg, mast: 0.6 m, boom: 45 deg, jib: -80 deg, tilt: 35 deg, rotator: 45 deg}}
  - {name: C, joints: {slew: 70 deg, mast: 0.9 m, boom: 30 deg, jib: -60 deg, tilt: 30 deg, rotator: 90 deg}}
timing:
  fractions: [0, 0.5, 1]
  durations: [6 s, 12 s]
trajectory: {profile: quintic, sample_rate: 100 Hz}   # at rest, without acceleration, at both ends
