# The Bullet rig (suspension arm, hub motor): only this library sees Bullet.
#
# Debian ships Bullet twice: float (libBulletDynamics.so, what FindBullet
# gives) and double (libBulletDynamics-float64.so,
# BulletConfig-float64.cmake, bullet-float64.pc: -DBT_USE_DOUBLE_PRECISION).
# The rig needs double (docs/rig.md), so it links the float64 build, with the
# define that matches it, and nothing links both (their symbols would clash).
find_path(PFW_BULLET64_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
add_library(pfw_bullet64 INTERFACE)
target_include_directories(pfw_bullet64 SYSTEM INTERFACE ${PFW_BULLET64_INCLUDE_DIR})
target_compile_definitions(pfw_bullet64 INTERFACE BT_USE_DOUBLE_PRECISION)
foreach(lib BulletDynamics BulletCollision LinearMath)
  find_library(PFW_BULLET64_${lib} NAMES ${lib}-float64 REQUIRED)
  target_link_libraries(pfw_bullet64 INTERFACE ${PFW_BULLET64_${lib}})
endforeach()

add_library(pfw_rig STATIC bullet_info.cpp rig.cpp)
target_link_libraries(pfw_rig PUBLIC pfw_common pfw_kernels PRIVATE pfw_bullet64)
