# The wheel (issue 3): rim, chainmail carcass, fill. So far: the carcass ring
# mesh and the chainmail net.
add_library(pfw_wheel STATIC carcass_mesh.cpp chainmail.cpp)
target_link_libraries(pfw_wheel PUBLIC pfw_common pfw_kernels)
