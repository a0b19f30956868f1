add_library(pfw_io STATIC
  config_schema.cpp
  config_load.cpp
  stl_reader.cpp
  lammps_data.cpp
  h5_journal.cpp
  run_writer.cpp
  checkpoint.cpp
  record_h5.cpp
  child_call.cpp
  sweep_file.cpp
  sweep_table.cpp
  candidates_file.cpp
  hdf5_library.cpp)
target_link_libraries(pfw_io PUBLIC pfw_common pfw_core pfw_ident pfw_wheel yaml-cpp nlohmann_json::nlohmann_json)
target_link_libraries(pfw_io PRIVATE hdf5::hdf5)
