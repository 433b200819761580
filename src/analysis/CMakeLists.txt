longjump_add_layer(analysis SOURCES layer.cpp DEPS longjump_experiments)
