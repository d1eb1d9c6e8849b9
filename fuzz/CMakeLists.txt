# libFuzzer targets (clang only), not built by default: the top-level CMakeLists adds this folder
# when SEAICE_BUILD_FUZZERS is on (docs/fuzzing.md):
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
#       -DSEAICE_BUILD_FUZZERS=ON -DSEAICE_BUILD_TESTS=OFF
# Each fuzzer compiles the code it feeds with its instrumentation and takes the rest (NetCDF
# writers, atomic files, the processes' name tables) from the uninstrumented libraries. A folder
# of its own that compiled a list of sources broke twice as those sources gained dependencies
# (CHANGELOG.md), so there is no standalone build.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SEAICE_BUILD_FUZZERS needs clang (CXX=clang++): libFuzzer is clang's")
endif()
set(SEAICE_FUZZ_FLAGS -g -O1 -fsanitize=fuzzer,address,undefined)

# The IABP and generic CSV readers and the quality control of what they read.
add_executable(fuzz_csv_reader csv_reader_fuzz.cc
               ${SEAICE_SOURCE_DIR}/observations/src/trajectory_csv.cc
               ${SEAICE_SOURCE_DIR}/observations/src/qc.cc)
target_compile_options(fuzz_csv_reader PRIVATE ${SEAICE_FUZZ_FLAGS})
target_link_options(fuzz_csv_reader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_csv_reader PRIVATE seaice_observations)

# The scene-file parser (model/src/scene/scene.cc and the key schema it reads, scene_schema.cc and
# scene_keys_*.cc) with the TOML library it uses (header-only toml++, so it is instrumented too).
file(GLOB SCENE_PARSER_SOURCES ${SEAICE_SOURCE_DIR}/model/src/scene/scene*.cc)
add_executable(fuzz_scene_parser scene_parser_fuzz.cc ${SCENE_PARSER_SOURCES})
target_include_directories(fuzz_scene_parser PRIVATE ${SEAICE_SOURCE_DIR}/model/src/scene)
target_compile_options(fuzz_scene_parser PRIVATE ${SEAICE_FUZZ_FLAGS})
target_link_options(fuzz_scene_parser PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_scene_parser PRIVATE seaice_model)
