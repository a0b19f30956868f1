# Shared include root and flags for everything under src/.
add_library(pfw_common INTERFACE)
target_include_directories(pfw_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}
                                                ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(pfw_common INTERFACE pfw_flags)
add_dependencies(pfw_common pfw_version_header)

# Dependencies point one way along the data flow:
#   kernels -> core -> io -> cli ;  ident -> io -> cli ;  ident -> diagnose -> compare -> cli
#   signal -> ident ;  signal -> wheel (its sensors' anti-alias filter)
#   io, run -> sweep -> cli (a sweep starts `pfwheel run` processes)
#   compare, sweep -> extend -> cli (candidates run as a sweep, each compared)
add_subdirectory(signal)
add_subdirectory(core)
add_subdirectory(rig)
add_subdirectory(wheel)
add_subdirectory(ident)
add_subdirectory(diagnose)
add_subdirectory(compare)
add_subdirectory(io)
add_subdirectory(run)
add_subdirectory(sweep)
add_subdirectory(extend)
add_subdirectory(cli)
