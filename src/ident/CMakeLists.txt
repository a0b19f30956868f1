add_library(pfw_ident STATIC ident_placeholder.cpp)
target_link_libraries(pfw_ident PUBLIC pfw_common Eigen3::Eigen)
