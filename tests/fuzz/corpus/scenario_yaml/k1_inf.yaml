noise: {distribution: student_t, student_t_dof: 3}
calibration_bias: {k1: +.INF, right_rotation_deg: [0, 0.1, 0]}
