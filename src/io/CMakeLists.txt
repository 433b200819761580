longjump_add_layer(io SOURCES table.cpp motion_columns_discovery.cpp c3d.cpp forceplate.cpp opensim.cpp
  export.cpp ik.cpp markerset.cpp recording.cpp lab_frame.cpp static_calibration.cpp
  marker_placement.cpp reference.cpp reference_writer.cpp trajectory_table.cpp DEPS longjump_model longjump_common)
