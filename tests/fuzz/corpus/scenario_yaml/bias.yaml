noise: {distribution: student_t, student_t_dof: 3}
calibration_bias: {k1: -0.08, right_rotation_deg: [0, 0.1, 0]}
