add_library(pfw_core STATIC
  materials.cpp
  neighbour_grid.cpp
  particles.cpp
  scene.cpp
  simulation.cpp
  time_step.cpp
  walls.cpp)
target_link_libraries(pfw_core PUBLIC pfw_common pfw_kernels OpenMP::OpenMP_CXX)
