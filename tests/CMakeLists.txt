include(GoogleTest)
# One test executable per *_test.cc file, so suites build and fail independently.
# Files named *_long_test.cc are labelled `long` and left out of the default run (ctest -LE long).
function(seaice_add_test_folder folder library)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    set(target ${folder}_${name})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE ${library} GTest::gtest GTest::gtest_main
                                            nlohmann_json::nlohmann_json)
    if(folder STREQUAL "cli")
      add_dependencies(${target} seaice)  # the tests run the program
    endif()
    target_compile_definitions(${target} PRIVATE
      SEAICE_SOURCE_DIR="${SEAICE_SOURCE_DIR}"
      SEAICE_BINARY="$<TARGET_FILE:seaice>"
      SEAICE_SHARED_DATA_DIR="${SEAICE_SOURCE_DIR}/../shared/data"
      SEAICE_MPIEXEC="${MPIEXEC_EXECUTABLE}")  # FindMPI's mpirun, for the tests that use ranks
    if(name MATCHES "_long_test$")
      gtest_discover_tests(${target} PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)
    else()
      gtest_discover_tests(${target} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endfunction()

seaice_add_test_folder(model seaice_model)
if(TARGET seaice_observations)
  seaice_add_test_folder(observations seaice_observations)
endif()
if(TARGET seaice_assimilation)
  seaice_add_test_folder(assimilation seaice_assimilation)
endif()
seaice_add_test_folder(cli seaice_model)

