longjump_add_layer(model SOURCES layer.cpp DEPS longjump_common)
