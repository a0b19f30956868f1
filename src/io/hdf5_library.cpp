#include "io/hdf5_library.hpp"

#include <hdf5.h>

namespace pfw::io {

void prepare_hdf5_library() {
  H5dont_atexit();                          // before any other HDF5 call
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

}  // namespace pfw::io
