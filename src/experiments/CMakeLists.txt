longjump_add_layer(experiments
  SOURCES phase_dynamics.cpp torque_bounds.cpp reference_motion.cpp
  DEPS longjump_ocp longjump_muscle longjump_dynamics longjump_io)
