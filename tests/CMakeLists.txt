find_package(GTest REQUIRED)
include(GoogleTest)
# Each area adds its own test executables in its subfolder.
