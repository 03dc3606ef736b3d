cmake_minimum_required(VERSION 3.22)
project(ibvs_testbed LANGUAGES CXX)

# ---- Build options ---------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent static libraries: the Python module (src/python) links them
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(IBVS_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(IBVS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(IBVS_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; see tests/fuzz/README.md)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(IBVS_WERROR)
  add_compile_options(-Werror)
endif()
if(IBVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- Dependencies (all Debian packages; see scripts/bootstrap) ------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
# What the libraries link: imgcodecs and videoio (with ≈ 200 libraries behind them) only reach
# the media module that src/io loads on first use (src/io/media.hpp).
set(IBVS_OPENCV_LIBS opencv_core opencv_imgproc opencv_calib3d)
set(IBVS_OPENCV_MEDIA_LIBS opencv_core opencv_imgcodecs opencv_videoio)
find_package(mujoco REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# Eigen and OpenCV headers trigger warnings we do not own: include them as system headers.
set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
                      "$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>")

# Paths that code needs at run time (models, scenarios) are baked in as the source tree.
add_compile_definitions(IBVS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# ---- Project libraries: one per src/ folder ------------------------------------------------
# Each src/<module>/CMakeLists.txt defines the library `ibvs_<module>`.
include_directories(${CMAKE_SOURCE_DIR}/src)
file(GLOB IBVS_MODULE_DIRS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/src/*)
list(SORT IBVS_MODULE_DIRS)
set(IBVS_EXCLUDE_MODULES "" CACHE STRING "src/ modules to leave out (development builds only)")
foreach(dir ${IBVS_MODULE_DIRS})
  get_filename_component(module ${dir} NAME)
  if(EXISTS ${dir}/CMakeLists.txt AND NOT module IN_LIST IBVS_EXCLUDE_MODULES)
    add_subdirectory(${dir})
  endif()
endforeach()

# ---- Tests and benchmarks ------------------------------------------------------------------
enable_testing()
include(GoogleTest)
# Tests that take > 15 s under the sanitizers: they get the label asan_slow besides their own, and
# scripts/test's sanitized stage leaves them out (`ctest -L unit -LE asan_slow`; the reasons are
# there). The normal suite runs them. IBVS_ASAN_SLOW_<executable>: GoogleTest names, `*` = any
# characters (as in --gtest_filter). A pattern that matches no test is reported by ctest.
set(IBVS_ASAN_SLOW_test_batch SweepFiles.RobustnessSweepsArePairedAndMeetTheirRequirements
    SweepRequire.BadRequirementsAreLocated)
set(IBVS_ASAN_SLOW_test_control AttitudePd.GridOfInitialAttitudesConverges)
set(IBVS_ASAN_SLOW_test_disturbance DrydenStatistics.VarianceAndWelchPsdAtPhysicsRate)
set(IBVS_ASAN_SLOW_test_empc EmpcVerification.* EmpcFile.RoundTripIsExactAndDeterministic
    EmpcClosedLoop.* EmpcOutside.* EmpcRegions.*)
set(IBVS_ASAN_SLOW_test_nmpc NmpcSolver.DenseAndMumpsLinearSolversAgree)
set(IBVS_ASAN_SLOW_test_vision BlobExtractor.ClutterOffTheBoard
    BlobExtractor.FindsFourBlobsAtOtherResolutions BlobExtractor.GaussianNoise
    BlobExtractor.FindsFourBlobsAcrossPoses BlobTracker.MatchesFullSearch)

# ibvs_add_test(NAME SOURCES ... LIBS ... [LABELS ...]): one GoogleTest executable under ctest,
# each test labelled LABELS (plus asan_slow when IBVS_ASAN_SLOW_<NAME> names it).
function(ibvs_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
  if(IBVS_ASAN_SLOW_${name})
    # The tests are only known at build time (discovery): a ctest script, included after the
    # discovered tests, relabels those that match (gtest_discover_tests' PROPERTIES cannot
    # carry two labels: CMake 3.25 flattens the list). ${name}_TESTS is the discovered list.
    set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}_asan_slow.cmake")
    set(labels "${T_LABELS};asan_slow")
    set(text "if(DEFINED ${name}_TESTS)\n")
    foreach(pattern ${IBVS_ASAN_SLOW_${name}})
      string(REPLACE "." "\\." regex "${pattern}")
      string(REPLACE "*" ".*" regex "${regex}")
      string(APPEND text "  set(matched FALSE)\n"
                         "  foreach(t IN LISTS ${name}_TESTS)\n"
                         "    if(t MATCHES [[^${regex}$]])\n"
                         "      set_tests_properties(\${t} PROPERTIES LABELS [[${labels}]])\n"
                         "      set(matched TRUE)\n"
                         "    endif()\n"
                         "  endforeach()\n"
                         "  if(NOT matched)\n"
                         "    message(WARNING [[${name}: no test matches '${pattern}' "
                         "(IBVS_ASAN_SLOW_${name}, CMakeLists.txt)]])\n"
                         "  endif()\n")
    endforeach()
    string(APPEND text "endif()\n")
    file(WRITE "${script}" "${text}")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
  endif()
endfunction()
# ibvs_add_benchmark(NAME SOURCES ... LIBS ...): built with the suite, run by hand (tests/bench/README.md).
function(ibvs_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

file(GLOB IBVS_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/tests/* ${CMAKE_SOURCE_DIR}/tests/*/*)
list(SORT IBVS_TEST_DIRS)
foreach(dir ${IBVS_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
