# Per-contact physics as pure, allocation-free, header-only functions (host and
# device): they need only <cmath>, so a GPU port compiles the same expressions.
add_library(pfw_kernels INTERFACE)
target_include_directories(pfw_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
