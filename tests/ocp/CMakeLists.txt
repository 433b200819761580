longjump_add_test(test_ocp CLI
  SOURCES test_problem.cpp test_derivatives.cpp test_solve.cpp test_nlp.cpp test_cli.cpp
          test_interior_path.cpp test_stall_monitor.cpp
  LIBS longjump_ocp)
