find_package(GTest REQUIRED)
include(GoogleTest)
# /usr/bin/python3 is Debian's interpreter with numpy/scipy/h5py; the first
# python3 on PATH may be another one without them.
set(PFW_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with Debian's numpy/scipy/h5py")

# tests/fuzz: the libFuzzer harnesses in a build configured with PFW_FUZZ=ON
# (the fuzz preset: clang, ASan+UBSan); in every other build, the same
# harnesses replaying their corpora and findings once (fuzz_replay.*).
set(PFW_FUZZ_AREA fuzz)

# Each area owns its subfolder and adds its own test executables there.
foreach(area architecture kernels core wheel rig io signal ident diagnose cli sweep perf postproc ${PFW_FUZZ_AREA})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
