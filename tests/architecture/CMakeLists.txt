# The module dependency rules of cmake/module_deps.cmake, checked on every
# include under src/ and kernels/.
add_test(NAME architecture.module_dependencies
         COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_module_deps.cmake)
set_tests_properties(architecture.module_dependencies PROPERTIES LABELS architecture)
