# Parameter sweeps: every point an ordinary `pfwheel run` process, local or
# as a Slurm job array, aggregated into sweep.csv and sweep.h5.
add_library(pfw_sweep STATIC sweep_runner.cpp)
target_link_libraries(pfw_sweep PUBLIC pfw_common pfw_io pfw_run nlohmann_json::nlohmann_json)
