longjump_add_test(test_cli SOURCES test_cli_model.cpp LIBS longjump_io longjump_model)
