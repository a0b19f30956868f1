# Extend the model and measure the gain (issue 12, part 4): the baseline and
# candidate ingredients over the measured conditions, as one sweep, each
# model compared with the measured table; the candidate that closes the gap.
add_library(pfw_extend STATIC extend.cpp)
target_link_libraries(pfw_extend PUBLIC pfw_compare pfw_sweep pfw_io pfw_common yaml-cpp nlohmann_json::nlohmann_json)
