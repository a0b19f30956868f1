# Tests of the signal-processing module: Butterworth design and filtering,
# Hilbert envelope, spectrum peak.
add_executable(pfw_signal_tests test_butterworth.cpp test_hilbert_spectrum.cpp)
target_link_libraries(pfw_signal_tests PRIVATE pfw_signal GTest::gtest_main)
gtest_discover_tests(pfw_signal_tests PROPERTIES LABELS signal)
