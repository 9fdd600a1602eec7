# chainFoam test suite, driven by ctest (run through tests/Alltest)
#   unit.*        GoogleTest, chain core against analytic results (ms)
#   case.*        OpenFOAM cases (blockMesh, decomposePar, solvers)
cmake_minimum_required(VERSION 3.18)
project(chainFoamTests CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(GTest REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
include(GoogleTest)
enable_testing()

set(PROJECT_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(CORE_DIR ${PROJECT_ROOT}/src/chainCore)

# The chain core is pure C++17/Eigen: compile it here without OpenFOAM
file(GLOB CORE_SOURCES ${CORE_DIR}/*.C)
add_library(chainCoreTest STATIC ${CORE_SOURCES})
set_source_files_properties(${CORE_SOURCES} PROPERTIES LANGUAGE CXX)
target_include_directories(chainCoreTest PUBLIC ${CORE_DIR})
target_link_libraries(chainCoreTest PUBLIC Eigen3::Eigen)
target_compile_options(chainCoreTest PRIVATE -Wall -Wextra)

file(GLOB UNIT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.C)
set_source_files_properties(${UNIT_SOURCES} PROPERTIES LANGUAGE CXX)
add_executable(chainCoreUnitTests ${UNIT_SOURCES})
target_link_libraries(chainCoreUnitTests chainCoreTest GTest::gtest GTest::gtest_main)
gtest_discover_tests(chainCoreUnitTests TEST_PREFIX "unit." DISCOVERY_TIMEOUT 60)

# Benchmarks are built (so they cannot rot) but never run as tests
file(GLOB BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/*.C)
if(BENCH_SOURCES)
  set_source_files_properties(${BENCH_SOURCES} PROPERTIES LANGUAGE CXX)
  add_executable(chainCoreBenchmark ${BENCH_SOURCES})
  target_link_libraries(chainCoreBenchmark chainCoreTest)
endif()

# OpenFOAM case tests: each folder under cases/ with an executable 'run'
file(GLOB CASE_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/cases/*)
foreach(dir ${CASE_DIRS})
  if(EXISTS ${dir}/run)
    get_filename_component(name ${dir} NAME)
    add_test(NAME case.${name}
             COMMAND bash ${dir}/run ${CMAKE_CURRENT_BINARY_DIR}/cases/${name})
    set_tests_properties(case.${name} PROPERTIES TIMEOUT 1200 LABELS case)
    # a case run on 2 or more MPI ranks takes the machine's cores: beside
    # another test its waiting ranks poll for the cores (two 2-rank risers
    # at once took 350 s each against 34 s alone)
    file(READ ${dir}/run runText)
    if(runText MATCHES "mpirun|Allrun-parallel")
      set_tests_properties(case.${name} PROPERTIES PROCESSORS 2)
    endif()
  endif()
endforeach()

# Regression suite: every tutorial's test mode (./Allrun -test) against the
# references in regression/references (tolerances: regression/tolerances.json),
# and on 2 processors where it has an Allrun-parallel;
# regression.check fails when a tutorial has no regression test
add_test(NAME regression.check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/regression/run --check)
set_tests_properties(regression.check PROPERTIES TIMEOUT 120 LABELS regression)
file(GLOB TUTORIAL_ALLRUNS ${PROJECT_ROOT}/tutorials/*/Allrun)
foreach(allrun ${TUTORIAL_ALLRUNS})
  get_filename_component(tdir ${allrun} DIRECTORY)
  get_filename_component(tname ${tdir} NAME)
  add_test(NAME regression.${tname}
           COMMAND ${CMAKE_COMMAND} -E env REGRESSION_DIR=${CMAKE_CURRENT_BINARY_DIR}/regression
                   bash ${CMAKE_CURRENT_SOURCE_DIR}/regression/run ${tname})
  set_tests_properties(regression.${tname} PROPERTIES TIMEOUT 1200 LABELS regression)
  # the same test mode on 2 processors (Allrun-parallel -test) against the
  # same serial references, within the same seed-to-seed tolerances
  if(EXISTS ${tdir}/Allrun-parallel)
    add_test(NAME regression.${tname}.parallel
             COMMAND ${CMAKE_COMMAND} -E env REGRESSION_DIR=${CMAKE_CURRENT_BINARY_DIR}/regression
                     bash ${CMAKE_CURRENT_SOURCE_DIR}/regression/run --parallel ${tname})
    set_tests_properties(regression.${tname}.parallel PROPERTIES TIMEOUT 1200 LABELS regression PROCESSORS 2)
  endif()
endforeach()

# Long runs of the tutorials under load from a second process (tests/long/run)
add_test(NAME long.tutorials COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/long/run ${CMAKE_CURRENT_BINARY_DIR}/long)
set_tests_properties(long.tutorials PROPERTIES TIMEOUT 2400 LABELS long)
