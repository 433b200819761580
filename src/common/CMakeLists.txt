longjump_add_layer(common SOURCES error.cpp atomic_file.cpp read_file.cpp cvodes_core.cpp paths.cpp
  toml_reader.cpp signal.cpp spline.cpp shell.cpp)
target_compile_definitions(longjump_common PRIVATE
  LONGJUMP_SHARED_DATA_DIR="${LONGJUMP_SHARED_DATA}")
