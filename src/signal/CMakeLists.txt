# Signal processing shared by the identification stage and the wheel's
# sensors: Butterworth design and (zero-phase) filtering, the Hilbert
# envelope, the amplitude spectrum and its peak. No physics here.
add_library(pfw_signal STATIC butterworth.cpp hilbert.cpp spectrum.cpp)
target_link_libraries(pfw_signal PUBLIC pfw_common Eigen3::Eigen)
