add_library(pfw_core STATIC core_placeholder.cpp)
target_link_libraries(pfw_core PUBLIC pfw_common pfw_kernels OpenMP::OpenMP_CXX)
