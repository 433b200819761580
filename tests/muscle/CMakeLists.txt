longjump_add_test(test_muscle
  SOURCES test_curves.cpp test_muscles.cpp
  LIBS longjump_muscle longjump_model)
