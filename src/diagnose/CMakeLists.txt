# Diagnosis stage: the LSDOF residual, a catalogue of candidate effects with
# their extended models (one file each under candidates/, listed in
# catalogue.cpp), model selection by held-out error. Physics-side library on
# top of pfw_ident; no HDF5, no JSON here.
file(GLOB PFW_DIAGNOSE_CANDIDATES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/candidates/*.cpp)
add_library(pfw_diagnose STATIC segment.cpp models.cpp fitting.cpp candidate.cpp catalogue.cpp diagnose.cpp
                                ${PFW_DIAGNOSE_CANDIDATES})
target_link_libraries(pfw_diagnose PUBLIC pfw_ident pfw_common Eigen3::Eigen)
