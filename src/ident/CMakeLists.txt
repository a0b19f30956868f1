# Identification stage: record I/O (CSV), the thesis's PIA, timefit, batch
# statistics. Physics-side library: no HDF5 here (that lives in src/io).
add_library(pfw_ident STATIC
  record.cpp lm_fit.cpp models.cpp varpro.cpp impact.cpp lsdof.cpp pia.cpp timefit.cpp stats.cpp identify.cpp)
# Ceres Solver (Debian's libceres-dev) minimises every fit (lm_fit.cpp).
find_package(Ceres 2.1 REQUIRED GLOBAL)
target_link_libraries(pfw_ident PUBLIC pfw_signal pfw_common Eigen3::Eigen PRIVATE Ceres::ceres)
