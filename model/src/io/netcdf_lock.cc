#include "seaice/model/io/netcdf_lock.h"

#include <hdf5.h>

namespace seaice {

std::recursive_mutex& netcdfMutex() {
  static std::recursive_mutex mutex;  // see the header: the library's state is process-wide
  return mutex;
}

NetcdfLock::NetcdfLock() : lock_(netcdfMutex()) {
  thread_local bool hdf5_printing_off = false;  // per thread, as HDF5's error stacks are
  if (!hdf5_printing_off) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    hdf5_printing_off = true;
  }
}

}  // namespace seaice
