longjump_add_layer(experiments
  SOURCES phase_dynamics.cpp
  DEPS longjump_ocp longjump_muscle longjump_dynamics longjump_io)
