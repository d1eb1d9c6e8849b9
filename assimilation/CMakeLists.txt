# Assimilation: observed trajectories carried as passive points in the model, observation
# operators, nudging, Ceres estimation of parameters and forcing, twin experiments.
# Ceres lives in few translation units (estimation and covariance): it is slow to compile.
file(GLOB SEAICE_ASSIMILATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(seaice_assimilation STATIC ${SEAICE_ASSIMILATION_SOURCES})
target_include_directories(seaice_assimilation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(seaice_assimilation PRIVATE SEAICE_SOURCE_DIR="${SEAICE_SOURCE_DIR}")
target_link_libraries(seaice_assimilation
  PUBLIC seaice_observations seaice_model Ceres::ceres MPI::MPI_CXX
  PRIVATE nlohmann_json::nlohmann_json GSL::gsl)
