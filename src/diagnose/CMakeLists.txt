# Diagnosis stage (issue 5): the LSDOF residual, a catalogue of candidate
# effects with their extended models, model selection by held-out error.
# Physics-side library on top of pfw_ident; no HDF5, no JSON here.
add_library(pfw_diagnose STATIC models.cpp diagnose.cpp)
target_link_libraries(pfw_diagnose PUBLIC pfw_ident pfw_common Eigen3::Eigen)
