longjump_add_layer(io SOURCES table.cpp DEPS longjump_model longjump_common)
