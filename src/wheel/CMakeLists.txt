# The wheel: the carcass ring mesh and its chainmail net, the wheel
# in the DEM (rim, carcass, fill), and the rolling drop test on the rig.
add_library(pfw_wheel STATIC carcass_sizing.cpp fill_packing.cpp carcass_mesh.cpp chainmail.cpp carcass.cpp wheel_model.cpp rolling_drop.cpp)
target_link_libraries(pfw_wheel PUBLIC pfw_common pfw_kernels pfw_core pfw_rig pfw_signal)
