# The Bullet rig (suspension arm, hub motor, pad): only this library sees Bullet.
add_library(pfw_rig STATIC bullet_info.cpp)
target_link_libraries(pfw_rig PUBLIC pfw_common PRIVATE pfw_bullet)
