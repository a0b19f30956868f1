#pragma once
// How pfwheel runs the HDF5 C library, set once at the start of main():
// its errors come back as exceptions with their reason (io/h5_util.hpp), not
// as its own diagnostic dumps on stderr; and it does not close files at exit
// (every writer closes its own; after a failed write, Debian's libhdf5
// 1.10.8 crashes closing the file again in its atexit handler, found with
// a full disk: docs/reliability.md).
namespace pfw::io {

void prepare_hdf5_library();

}  // namespace pfw::io
