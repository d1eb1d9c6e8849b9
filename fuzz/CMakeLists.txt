# libFuzzer targets (clang only), not built by default. Two ways to build them (docs/fuzzing.md):
#  - standalone:  CXX=clang++ CC=clang cmake -S fuzz -B build-fuzz -DSEAICE_BUILD_FUZZERS=ON
#  - in the main build, where the top-level CMakeLists adds this folder when SEAICE_BUILD_FUZZERS.
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(seaice_fuzz LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(Eigen3 3.3 REQUIRED CONFIG)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
  get_filename_component(SEAICE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
endif()
option(SEAICE_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

if(SEAICE_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SEAICE_BUILD_FUZZERS needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  # The readers are compiled into the fuzzer with its instrumentation (the libraries are not).
  set(READER_SOURCES
    ${SEAICE_SOURCE_DIR}/observations/src/trajectory_csv.cc
    ${SEAICE_SOURCE_DIR}/observations/src/trajectory_netcdf.cc
    ${SEAICE_SOURCE_DIR}/observations/src/time.cc
    ${SEAICE_SOURCE_DIR}/observations/src/qc.cc
    ${SEAICE_SOURCE_DIR}/observations/src/land_mask.cc
    ${SEAICE_SOURCE_DIR}/model/src/io/netcdf_file.cc
    ${SEAICE_SOURCE_DIR}/model/src/io/netcdf_lock.cc
    ${SEAICE_SOURCE_DIR}/model/src/io/time_utils.cc)
  find_package(PROJ REQUIRED CONFIG)
  find_library(SEAICE_FUZZ_SHAPELIB NAMES shp REQUIRED)
  pkg_check_modules(SEAICE_FUZZ_HDF5 REQUIRED IMPORTED_TARGET hdf5)  # netcdf_lock.cc
  add_executable(fuzz_csv_reader csv_reader_fuzz.cc ${READER_SOURCES})
  target_include_directories(fuzz_csv_reader PRIVATE
    ${SEAICE_SOURCE_DIR}/observations/include ${SEAICE_SOURCE_DIR}/model/include)
  target_compile_options(fuzz_csv_reader PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_csv_reader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_csv_reader PRIVATE Eigen3::Eigen PkgConfig::NETCDF PROJ::proj
                        PkgConfig::SEAICE_FUZZ_HDF5 ${SEAICE_FUZZ_SHAPELIB})

  # The scene-file parser (model/src/scene/scene.cc) and the TOML library it uses (header-only toml++,
  # so it is instrumented too).
  find_package(tomlplusplus QUIET CONFIG)
  add_executable(fuzz_scene_parser scene_parser_fuzz.cc ${SEAICE_SOURCE_DIR}/model/src/scene/scene.cc
                                   ${SEAICE_SOURCE_DIR}/model/src/geometry/geometry.cc)
  target_include_directories(fuzz_scene_parser PRIVATE ${SEAICE_SOURCE_DIR}/model/include)
  target_compile_options(fuzz_scene_parser PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_scene_parser PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_scene_parser PRIVATE Eigen3::Eigen)
  if(TARGET tomlplusplus::tomlplusplus)
    target_link_libraries(fuzz_scene_parser PRIVATE tomlplusplus::tomlplusplus)
  endif()
endif()
