add_library(pfw_io STATIC io_placeholder.cpp)
target_link_libraries(pfw_io PUBLIC pfw_common pfw_core pfw_ident yaml-cpp nlohmann_json::nlohmann_json)
target_link_libraries(pfw_io PRIVATE hdf5::hdf5)
