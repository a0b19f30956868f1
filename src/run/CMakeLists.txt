# The runs (use cases): the one run loop, a scene run, a rolling drop test
# run with its virtual record and identification. What the CLI, and later
# sweeps and extend, call; no command-line parsing and no printing here.
add_library(pfw_run STATIC run_context.cpp run_loop.cpp scene_run.cpp drop_run.cpp drop_ensemble.cpp timing_report.cpp charge_report.cpp)
target_link_libraries(pfw_run PUBLIC pfw_common pfw_io pfw_core pfw_wheel pfw_ident OpenMP::OpenMP_CXX)
