# The simulated wheel against the measured one (issue 12, part 2): simulated
# drop records through the thesis's identification stage, per measured
# condition, with scores and the diagnosis of each condition's records.
# Reads record CSVs and the measured table (plain CSV); no HDF5, no JSON.
add_library(pfw_compare STATIC compare.cpp)
target_link_libraries(pfw_compare PUBLIC pfw_diagnose pfw_ident pfw_common)
