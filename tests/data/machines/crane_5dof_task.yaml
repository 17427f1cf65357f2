name: place a tilted plate
load: {name: plate, mass: 250 kg, com: [0 m, 0 m, 0.5 m], box: [1.2 m, 0.8 m, 0.1 m]}
path:
  - {name: rest, joints: {slew: -20 deg, boom: 30 deg, jib: -80 deg, tilt: 50 deg, rotator: 0 deg}}
  - {name: over, position: [4.0 m, 1.0 m, 2.0 m], yaw: 30 deg, pitch: 0 deg}
  - {name: place, position: [3.0 m, 3.0 m, 1.0 m], yaw: 60 deg, pitch: -20 deg}
timing:
  fractions: [0, 0.4, 1]
  durations: [10 s]
trajectory: {profile: cubic-via, sample_rate: 100 Hz}
ik:
  branch: {jib: negative}
