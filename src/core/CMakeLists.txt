add_library(pfw_core STATIC
  charge_measures.cpp
  materials.cpp
  neighbour_grid.cpp
  pair_forces.cpp
  particle_pass.cpp
  particles.cpp
  scene.cpp
  simulation.cpp
  time_step.cpp
  walls.cpp)
target_link_libraries(pfw_core PUBLIC pfw_common pfw_kernels OpenMP::OpenMP_CXX)
# The contact-law loops of the pair and wall passes are written to be
# vectorised (pair_forces.cpp, particle_pass.cpp). errno and trapping math would forbid that: the loop
# computes sqrt for every lane, and selects where the kernels branch. Neither
# flag changes the value of any operation the code keeps. (GCC spells the
# loop vectoriser -ftree-loop-vectorize, clang -fvectorize: the fuzz and
# tsan presets build with clang.)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(pfw_loop_vectorize "-fvectorize")
else()
  set(pfw_loop_vectorize "-ftree-loop-vectorize")
endif()
set_source_files_properties(pair_forces.cpp particle_pass.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-math-errno;-fno-trapping-math;${pfw_loop_vectorize}")
