"""The physics stages: batched inverse dynamics, actuator demand, the pump model."""
