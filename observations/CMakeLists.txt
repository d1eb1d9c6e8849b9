# Observations: trajectory readers and writers (IABP CSV, generic CSV, CF trajectory NetCDF), quality
# control, fixed-time positions and daily velocities, and the buoy-validation statistics and baselines.
file(GLOB SEAICE_OBSERVATIONS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(seaice_observations STATIC ${SEAICE_OBSERVATIONS_SOURCES})
target_include_directories(seaice_observations PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# shapelib (Debian libshp-dev) reads the GSHHG land polygons for the on-land QC rule.
find_library(SEAICE_SHAPELIB_LIBRARY NAMES shp REQUIRED)
find_path(SEAICE_SHAPELIB_INCLUDE_DIR shapefil.h REQUIRED)
target_include_directories(seaice_observations PRIVATE ${SEAICE_SHAPELIB_INCLUDE_DIR})

target_link_libraries(seaice_observations
  PUBLIC seaice_model
  PRIVATE nlohmann_json::nlohmann_json PROJ::proj ${SEAICE_SHAPELIB_LIBRARY})
target_compile_definitions(seaice_observations PRIVATE SEAICE_SOURCE_DIR="${SEAICE_SOURCE_DIR}")
