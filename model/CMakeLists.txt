# The forward model: cell state, kernels, neighbours, tessellation, physics, time stepping, scenes.
# CGAL lives in voronoi.cc alone (it is slow to compile); keep it that way.
file(GLOB SEAICE_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cc)
add_library(seaice_model STATIC ${SEAICE_MODEL_SOURCES})
target_include_directories(seaice_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(seaice_model
  PUBLIC Eigen3::Eigen nanoflann::nanoflann tomlplusplus::tomlplusplus spdlog::spdlog OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json
  PRIVATE CGAL::CGAL GSL::gsl PROJ::proj PkgConfig::NETCDF)
# EIGEN_DONT_PARALLELIZE: with OpenMP on, Eigen splits large matrix products over OpenMP's
# default team and picks its blocking by the team's size, so a product's rounding (the cycled
# analysis's Kalman update) followed OMP_NUM_THREADS, not --threads: measured, a reanalysis gave
# other last digits under mpirun (one core per rank) than in one process. Every parallel loop of
# the project names its own thread count; Eigen's products run on the calling thread.
target_compile_definitions(seaice_model PUBLIC SEAICE_SOURCE_DIR="${SEAICE_SOURCE_DIR}"
                                               EIGEN_DONT_PARALLELIZE)
# shapelib (Debian libshp-dev) reads the GSHHG land polygons of python-cartopy-data (coastline.cc).
find_library(SHP_LIBRARY shp REQUIRED)
target_link_libraries(seaice_model PRIVATE ${SHP_LIBRARY})
# HDF5 (under NetCDF-4) directly only to silence its per-thread error printing (netcdf_lock.cc).
pkg_check_modules(SEAICE_HDF5 REQUIRED IMPORTED_TARGET hdf5)
target_link_libraries(seaice_model PRIVATE PkgConfig::SEAICE_HDF5)
