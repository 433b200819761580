longjump_add_test(test_common SOURCES test_error.cpp test_paths.cpp LIBS longjump_common)
