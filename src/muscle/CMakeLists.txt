longjump_add_layer(muscle SOURCES layer.cpp DEPS longjump_model)
