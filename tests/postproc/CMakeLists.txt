# The postproc scripts (postproc/*.py): --help, option help texts, the plots
# on a small drop run's outputs (data/drop_small), how plot_identify.py finds
# pfwheel (pytest with Debian's python3-h5py, -scipy, -matplotlib; ~15 s).
add_test(NAME postproc.scripts
         COMMAND ${PFW_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(postproc.scripts PROPERTIES
  ENVIRONMENT "PFWHEEL=$<TARGET_FILE:pfwheel>" LABELS "postproc" TIMEOUT 120)
