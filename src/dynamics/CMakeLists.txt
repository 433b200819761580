longjump_add_layer(dynamics SOURCES multibody_dynamics.cpp simbody_reference.cpp simulator.cpp DEPS longjump_model)
