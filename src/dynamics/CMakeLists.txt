longjump_add_layer(dynamics SOURCES multibody_dynamics.cpp newton_euler.cpp simbody_reference.cpp phase_sequence.cpp simulator.cpp DEPS longjump_model)
