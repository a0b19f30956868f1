# I/O layer tests: config loading and --set, STL and LAMMPS readers, the run
# writer (read back with the HDF5 C API and h5py), and the bad-config CLI checks.
add_executable(pfw_io_tests
  test_config_load.cpp
  test_overrides.cpp
  test_stl.cpp
  test_lammps_data.cpp
  test_run_writer.cpp)
# The tests read HDF5 back themselves; only tests and src/io see HDF5.
target_link_libraries(pfw_io_tests PRIVATE pfw_io hdf5::hdf5 GTest::gtest_main)
target_compile_definitions(pfw_io_tests PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PFW_PYTHON="${PFW_PYTHON}")
gtest_discover_tests(pfw_io_tests WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TEST_PREFIX "io.")

# The issue's malformed-config requirement, through the command line: each
# config gives exit 2, the expected message, and no output files.
# `pfwheel run` must load the config (load_scene_config) before it creates
# anything under --out.
option(PFW_CLI_RUN_READY "Register the pfwheel-run bad-config tests" ON)
if(PFW_CLI_RUN_READY)
  set(bad ${CMAKE_CURRENT_SOURCE_DIR}/bad_configs)
  # name | config | expected substring of stderr | --set (optional)
  set(cases
    "unknown_key|unknown_key.yaml|walls[1].motoin: unknown key (allowed:|"
    "wrong_type|wrong_type.yaml|time.duration_s: value 'a tenth': must be a number > 0|"
    "negative_radius|negative_radius.yaml|particles.radius_m: value '-0.00635': must be > 0|"
    "missing_section|missing_section.yaml|materials: required section is missing|"
    "bad_restitution|bad_restitution.yaml|materials[0].restitution: value '1.5': must be in (0, 1]|"
    "not_yaml|not_yaml.yaml|: line 6: not valid YAML:|"
    "bad_enum|bad_enum.yaml|contact.normal_damping: value 'hooke': must be one of exact_restitution, tsuji|"
    "unknown_material|unknown_material.yaml|walls[0].material: value 'steel': no material of that name (defined: pp)|"
    "short_vector|short_vector.yaml|gravity_mps2: value '[0, -9.81]': must be a list of exactly 3 numbers|"
    "missing_mesh|missing_mesh.yaml|walls[2].mesh_file: value 'no_such_mesh.stl': must name an existing file|"
    "bad_set_path|good.yaml|--set walls[0].motoin.rpm=44: no key 'walls[0].motoin' in the config schema|walls[0].motoin.rpm=44"
    "bad_set_value|good.yaml|particles.count: value '-5': must be >= 1 (value from --set)|particles.count=-5")
  foreach(c IN LISTS cases)
    string(REPLACE "|" ";" f "${c}")
    list(GET f 0 name)
    list(GET f 1 config)
    list(GET f 2 expect)
    list(GET f 3 set)
    add_test(NAME io.cli_bad_config.${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:pfwheel> -DCONFIG=${bad}/${config}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_config_out/${name} "-DEXPECT=${expect}" "-DSET=${set}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_config.cmake)
  endforeach()
endif()
