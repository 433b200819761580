longjump_add_layer(experiments
  SOURCES phase_dynamics.cpp torque_bounds.cpp experiment.cpp
  DEPS longjump_ocp longjump_muscle longjump_dynamics longjump_io)
