# The OCP engine knows nothing of biomechanics: it depends on common only.
longjump_add_layer(ocp SOURCES layer.cpp DEPS longjump_common)
