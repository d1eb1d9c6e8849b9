#include "seaice/model/netcdf_lock.h"

namespace seaice {

std::recursive_mutex& netcdfMutex() {
  static std::recursive_mutex mutex;  // see the header: the library's state is process-wide
  return mutex;
}

}  // namespace seaice
