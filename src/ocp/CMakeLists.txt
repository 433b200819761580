# The OCP engine knows nothing of biomechanics: it depends on common only.
longjump_add_layer(ocp SOURCES
  functions.cpp
  problem.cpp
  iterate.cpp
  transcription.cpp
  detail/layout.cpp
  detail/integrator.cpp
  detail/evaluator.cpp
  detail/thread_pool.cpp
  detail/hessian.cpp
  detail/stall_monitor.cpp
  detail/linear_solver.cpp
  nlp.cpp
  solver.cpp
  examples.cpp
  benchmark.cpp
  DEPS longjump_common)
