#pragma once
// NetCDF-C as Debian builds it (4.9 over an HDF5 without thread safety) is not thread-safe: two
// threads inside the library at once (two sweep members on std::threads, each creating its
// cells.nc) crash in NC_create. The project's one NetCDF wrapper (netcdf_file.h), the only code
// that calls the library, holds this process-wide lock for each of its calls into it, so a file
// may stay open for a whole run (cells.nc) while other threads read and write other files.
// Members in different MPI ranks are processes and do not share it. This is the project's one
// piece of process-wide mutable state, because the library's is.
#include <mutex>

namespace seaice {

std::recursive_mutex& netcdfMutex();

// Holds netcdfMutex() for its lifetime (recursive: nested uses in one thread are fine). The
// first lock in a thread also switches off HDF5's automatic error printing in that thread:
// Debian's HDF5 is built thread-safe, with an error stack per thread, and NetCDF switches the
// printing off only in the thread that first used it, so a second thread printed "HDF5-DIAG"
// traces for every attribute NetCDF probes for and does not find (errors NetCDF handles).
class NetcdfLock {
 public:
  NetcdfLock();
  NetcdfLock(const NetcdfLock&) = delete;
  NetcdfLock& operator=(const NetcdfLock&) = delete;

 private:
  std::lock_guard<std::recursive_mutex> lock_;
};

}  // namespace seaice
