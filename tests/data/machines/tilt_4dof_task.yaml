name: level, then tipped
load: {name: gravel, mass: 200 kg, com: [0.6 m, 0 m, 0 m], box: [0.5 m, 0.5 m, 0.5 m]}
path:
  - {name: A, position: [4.5 m, -1.0 m, 1.0 m], pitch: 0 deg}
  - {name: B, position: [3.5 m, 2.0 m, 2.5 m], pitch: -35 deg}
timing: {times: [0 s, 6 s]}
ik:
  branch: {jib: negative}
