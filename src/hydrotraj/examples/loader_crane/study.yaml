# A small study of the example: which loads can the crane carry in which time?
# Run: hydrotraj sweep study.yaml --out study-out   (72 cases, under a minute on a laptop)
machine: machine.yaml            # relative to this file
task: task.yaml
axes:
  - path: task.load.mass         # the pallet's mass
    grid: {from: 200 kg, to: 1600 kg, steps: 8}
  - path: task.duration          # the total duration of the motion S -> M -> E
    grid: {from: 6 s, to: 14 s, steps: 9}
batch: 8                         # cases per Dask task
