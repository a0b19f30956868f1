add_executable(pfwheel main.cpp cmd_run.cpp cmd_bench.cpp cmd_identify.cpp cmd_diagnose.cpp cmd_sweep.cpp cmd_compare.cpp cmd_extend.cpp cmd_recover.cpp)
target_link_libraries(pfwheel PRIVATE pfw_common pfw_run pfw_io pfw_core pfw_rig pfw_wheel pfw_ident pfw_diagnose pfw_compare pfw_sweep pfw_extend CLI11::CLI11 nlohmann_json::nlohmann_json)
# compare's default measured table: the one in this source tree.
target_compile_definitions(pfwheel PRIVATE PFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
