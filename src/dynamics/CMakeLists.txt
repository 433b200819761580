longjump_add_layer(dynamics SOURCES layer.cpp DEPS longjump_model)
