name: base task
load: {name: crate, mass: 500 kg, com: [0 m, 0 m, 0.5 m], box: [1 m, 1 m, 1 m]}
path:
  - {name: A, position: [2 m, 0 m, 1 m], yaw: 0 deg}
  - {name: B, position: [1.5 m, 1.5 m, 1.2 m]}
  - {name: C, position: [0 m, 2 m, 1 m], yaw: 90 deg}
timing:
  fractions: [0, 0.5, 1]
  durations: [5 s, 8 s]
trajectory:
  profile: cubic-via
  sample_rate: 100 Hz
obstacles:
  - {name: post, cylinder: {center: [5 m, 5 m], radius: 0.2 m, z: [0 m, 3 m]}}
  - {name: post, box: {min: [6 m, 6 m, 0 m], max: [7 m, 7 m, 1 m]}}
