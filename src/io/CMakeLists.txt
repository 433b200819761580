longjump_add_layer(io SOURCES layer.cpp DEPS longjump_model)
