# The postproc scripts (postproc/*.py): --help, option help texts, the plots
# on a small drop run's outputs (data/drop_small), how plot_identify.py finds
# pfwheel, the drop-test estimator of critical_speed.py on synthetic steps
# (pytest with Debian's python3-h5py, -scipy, -matplotlib; ~15 s).
add_test(NAME postproc.scripts
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_postproc.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_critical_speed_drop.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(postproc.scripts PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "postproc" TIMEOUT 120)
# Frames through ParaView's pvbatch (long: needs paraview, python3-paraview, xvfb).
add_test(NAME postproc.render
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_render.py)
set_tests_properties(postproc.render PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "postproc;long" TIMEOUT 900)
