# Expected error for each bad file: the YAML path of the field (InputError.field) and a
# phrase the message must contain. Files named machine_* are machine files (loaded with
# hydrotraj.files.build.load_plant), task_* are task files (files.build.load_task_spec).
# Every file is ../base_machine.yaml or ../base_task.yaml (without its comment line) with
# one mistake.
machine_missing_chain.yaml: {field: "", contains: "'dh'"}
machine_missing_joint_name.yaml: {field: "dh.joints[1].name", contains: missing}
machine_missing_body_mass.yaml: {field: "dh.joints[0].body.mass", contains: missing}
machine_missing_bore.yaml: {field: "actuators[0].bore", contains: missing}
machine_missing_stroke.yaml: {field: "actuators[0].stroke", contains: missing}
machine_missing_displacement.yaml: {field: "actuators[1].displacement", contains: missing}
machine_missing_actuator_type.yaml: {field: "actuators[1]", contains: "'type'"}
machine_missing_pump_relief.yaml: {field: "pumps[0].relief_pressure", contains: missing}
# A misspelt field is both missing and unknown; the message must suggest the right name.
machine_misspelt_bore.yaml: {field: "actuators[0].bore", contains: "did you mean 'bore'"}
machine_misspelt_mass.yaml: {field: "dh.joints[1].body.mass", contains: "did you mean 'mass'"}
machine_wrong_unit_bore.yaml: {field: "actuators[0].bore", contains: length}
machine_wrong_unit_pressure.yaml: {field: "pumps[0].relief_pressure", contains: pressure}
machine_wrong_unit_angle.yaml: {field: "dh.joints[1].alpha", contains: angle}
machine_negative_mass.yaml: {field: "dh.joints[1].body.mass", contains: "between 1e-09 kg and 1 000 000 kg"}
machine_zero_bore.yaml: {field: "actuators[0].bore", contains: "between 1 mm and 2 000 mm"}
machine_negative_bore.yaml: {field: "actuators[0].bore", contains: "between 1 mm and 2 000 mm"}
machine_rod_equals_bore.yaml: {field: "actuators[0].rod", contains: "smaller than bore"}
machine_rod_wider_than_bore.yaml: {field: "actuators[0].rod", contains: "smaller than bore"}
# A stroke longer than the closed length (the closed length holds the stroke and the ends).
machine_stroke_longer_than_closed.yaml: {field: "actuators[0].stroke", contains: "shorter than the closed length"}
machine_efficiency_zero.yaml: {field: "actuators[0].eta_m", contains: "between 0.01 and 1"}
machine_efficiency_above_one.yaml: {field: "actuators[1].eta_v", contains: "between 0.01 and 1"}
machine_nan_mass.yaml: {field: "dh.joints[0].body.mass", contains: finite}
machine_nan_stroke.yaml: {field: "actuators[0].stroke", contains: finite}
machine_inf_closed_length.yaml: {field: "actuators[0].closed_length", contains: finite}
machine_inf_pressure.yaml: {field: "pumps[0].relief_pressure", contains: finite}
machine_inertia_not_positive_definite.yaml: {field: "dh.joints[2].body.inertia", contains: "positive definite"}
machine_inertia_triangle_inequality.yaml: {field: "dh.joints[2].body.inertia", contains: triangle}
# 'gravity: 9.81: m/s^2' is line 2 (no comment line); the second ':' is column 14.
machine_broken_yaml_syntax.yaml: {field: "line 2, column 14", contains: "not valid YAML"}
machine_top_level_list.yaml: {field: "", contains: mapping}
machine_unknown_actuator_joint.yaml: {field: "actuators[1].joint", contains: "unknown joint 'swing'"}
machine_actuator_on_coupled_joint.yaml: {field: "actuators[0].joint", contains: coupled}
machine_pump_feeds_unknown_actuator.yaml: {field: "pumps[0].feeds[2]", contains: "unknown actuator 'winch'"}
machine_actuator_fed_by_no_pump.yaml: {field: "actuators[1].relief_pressure", contains: "no pump"}
machine_coupling_unknown_joint.yaml: {field: "couplings[0].joint", contains: "unknown joint 'knuckle'"}
machine_coupling_unknown_master.yaml: {field: "couplings[0].masters.jib", contains: "unknown joint 'jib'"}
machine_cylinder_not_adjacent.yaml: {field: "actuators[0].base_end.link", contains: "parent body of joint 'boom'"}
machine_limits_reversed.yaml: {field: "dh.joints[1].limits", contains: "lower < upper, found ['80 deg', '-10 deg']"}
task_missing_load_mass.yaml: {field: "load.mass", contains: missing}
task_missing_path.yaml: {field: "path", contains: missing}
task_missing_timing.yaml: {field: "timing", contains: missing}
task_missing_position.yaml: {field: "path[1]", contains: "give either 'position'"}
task_negative_load_mass.yaml: {field: "load.mass", contains: "between 1e-09 kg and 1 000 000 kg"}
task_inf_load_mass.yaml: {field: "load.mass", contains: finite}
task_nan_position.yaml: {field: "path[1].position[0]", contains: finite}
task_wrong_unit_position.yaml: {field: "path[0].position[1]", contains: length}
# Two fractions for three path points: the fault is in 'timing', so the field must say so.
task_timing_fractions_mismatch_path.yaml: {field: "timing.fractions", contains: "3 path points"}
task_fractions_not_ending_at_one.yaml: {field: "timing", contains: "0 to 1"}
task_negative_duration.yaml: {field: "timing.durations[1]", contains: "between 0.001 s and 100 000 s"}
task_wrong_unit_duration.yaml: {field: "timing.durations[0]", contains: time}
task_misspelt_durations.yaml: {field: "timing.duration", contains: "did you mean 'durations'"}
task_unknown_profile.yaml: {field: "trajectory.profile", contains: "cubic-via"}
# The '[' closes but the '{' of point B does not: the parser stops at point C's '-'.
task_broken_yaml_syntax.yaml: {field: "line 6, column 3", contains: "not valid YAML"}
task_empty_file.yaml: {field: "", contains: mapping}
task_obstacle_name_twice.yaml: {field: "obstacles[1].name", contains: "obstacle name 'post' is used twice"}
