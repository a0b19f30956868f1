# I/O layer tests: config loading and --set, STL and LAMMPS readers, the run
# writer (read back with the HDF5 C API and h5py), and the bad-config CLI checks.
add_executable(pfw_io_tests
  test_config_load.cpp
  test_overrides.cpp
  test_stl.cpp
  test_lammps_data.cpp
  test_run_writer.cpp
  test_h5_journal.cpp
  test_child_call.cpp)
# The tests read HDF5 back themselves; only tests and src/io see HDF5.
target_link_libraries(pfw_io_tests PRIVATE pfw_io hdf5::hdf5 GTest::gtest_main)
target_compile_definitions(pfw_io_tests PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PFW_PYTHON="${PFW_PYTHON}"
                                                PFW_PFWHEEL="$<TARGET_FILE:pfwheel>")  # pfwheel recover
add_dependencies(pfw_io_tests pfwheel)
gtest_discover_tests(pfw_io_tests WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TEST_PREFIX "io.")

# The issue's malformed-config requirement, through the command line: each
# config gives exit 2, the expected message, and no output files.
# `pfwheel run` must load the config (load_scene_config) before it creates
# anything under --out.
option(PFW_CLI_RUN_READY "Register the pfwheel-run bad-config tests" ON)
if(PFW_CLI_RUN_READY)
  # One call per case: name, config under bad_configs/, a literal substring the
  # error message must contain, and an optional --set. (A function, not a CMake
  # list of cases: the messages' unbalanced brackets would split a list wrongly.)
  function(pfw_bad_config name config expect)
    set(set_arg "")
    if(ARGC GREATER 3)
      set(set_arg "${ARGV3}")
    endif()
    set(path ${CMAKE_CURRENT_SOURCE_DIR}/bad_configs/${config})
    if(IS_ABSOLUTE ${config})
      set(path ${config})
    endif()
    add_test(NAME io.cli_bad_config.${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:pfwheel>
                     -DCONFIG=${path}
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_config_out/${name} "-DEXPECT=${expect}" "-DSET=${set_arg}"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bad_config.cmake)
  endfunction()
  pfw_bad_config(unknown_key unknown_key.yaml "walls[1].motoin: unknown key (allowed:")
  pfw_bad_config(wrong_type wrong_type.yaml "time.duration_s: value 'a tenth': must be a number > 0")
  pfw_bad_config(negative_radius negative_radius.yaml "particles.radius_m: value '-0.00635': must be > 0")
  pfw_bad_config(missing_section missing_section.yaml "materials: required section is missing")
  pfw_bad_config(bad_restitution bad_restitution.yaml "materials[0].restitution: value '1.5': must be in (0, 1]")
  pfw_bad_config(not_yaml not_yaml.yaml ": line 6: not valid YAML:")
  pfw_bad_config(bad_enum bad_enum.yaml
                 "contact.normal_damping: value 'hooke': must be one of tsuji")
  pfw_bad_config(unknown_material unknown_material.yaml
                 "walls[0].material: value 'steel': no material of that name (defined: pp)")
  pfw_bad_config(short_vector short_vector.yaml
                 "gravity_mps2: value '[0, -9.81]': must be a list of exactly 3 numbers")
  pfw_bad_config(missing_mesh missing_mesh.yaml
                 "walls[2].mesh_file: value 'no_such_mesh.stl': must name an existing file")
  pfw_bad_config(bad_set_path good.yaml
                 "--set walls[0].motoin.rpm=44: no key 'walls[0].motoin' in the config schema" "walls[0].motoin.rpm=44")
  # A time step above the stable limit (the Rayleigh time) is refused with the limit.
  pfw_bad_config(step_above_limit good.yaml
                 "time.step_s: value '0.01': above the stable limit: the Rayleigh time T_R = 0.0003297 s" "time.step_s=0.01")
  # A lattice that cannot hold the count is refused before anything is written.
  pfw_bad_config(lattice_too_small good.yaml
                 "particles.count: value '1000000': the lattice inside wall" "particles.count=1000000")
  pfw_bad_config(bad_set_value good.yaml
                 "particles.count: value '-5': must be >= 1 (value from --set)" "particles.count=-5")
  # Drop test configs (wheel_test:), through the same loader rules.
  pfw_bad_config(wheel_bad_model wheel_bad_model.yaml
                 "carcass.model: value 'chainmale': must be one of rigid, chainmail")
  pfw_bad_config(wheel_retired_key wheel_retired_key.yaml
                 "carcass.link_damping_ratio: retired key: a ratio of each link's two-node mode made the dashpot follow the mesh size")
  pfw_bad_config(wheel_unknown_key ${PROJECT_SOURCE_DIR}/configs/rdt/small.yaml
                 "--set wheel_test.rmp=44: no key 'wheel_test.rmp' in the config schema" "wheel_test.rmp=44")
  pfw_bad_config(wheel_fill_too_full ${PROJECT_SOURCE_DIR}/configs/rdt/small.yaml
                 "fill.fill_pct: value '100': asks for 1500 spheres" "fill.fill_pct=100")
  pfw_bad_config(wheel_aliasing ${PROJECT_SOURCE_DIR}/configs/rdt/small.yaml
                 "wheel_test.anti_alias_cutoff_hz: value '300': must be below the Nyquist frequency"
                 "wheel_test.anti_alias_cutoff_hz=300")
  pfw_bad_config(wheel_links_too_stiff wheel_step_limited_links.yaml
                 "carcass.link_stiffness_n_per_m: value '1e+09': the chainmail's links are too stiff for the step")
  pfw_bad_config(wheel_zero_gravity ${PROJECT_SOURCE_DIR}/configs/rdt/small.yaml
                 "gravity_mps2: value '[0, 0, 0]': a drop test needs gravity along -y" "gravity_mps2=[0,0,0]")
  pfw_bad_config(wheel_link_stiffness_needs_step_limited ${PROJECT_SOURCE_DIR}/configs/rdt/small.yaml
                 "carcass.link_stiffness_n_per_m: value '1e+09': applies to carcass.link_law step_limited only"
                 "carcass.link_stiffness_n_per_m=1e9")
  pfw_bad_config(wheel_unknown_material ${PROJECT_SOURCE_DIR}/configs/rdt/small.yaml
                 "pad.material: value 'rubber': no material of that name" "pad.material=rubber")
endif()
