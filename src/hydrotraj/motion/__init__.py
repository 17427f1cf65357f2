"""The motion stages: IK at the path points, the joint path q(s), time laws s(t), and sampled
trajectories."""
