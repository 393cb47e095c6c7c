cmake_minimum_required(VERSION 3.20)
project(frugal VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(FRUGAL_NATIVE "Tune for this CPU (-march=native)" ON)
if(FRUGAL_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Sanitizer builds (scripts/sanitize.sh: address,undefined with clang 14 in build-asan/): every
# target instrumented, the first error fatal.
set(FRUGAL_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined or thread; empty: none")
if(FRUGAL_SANITIZE)
  add_compile_options(-fsanitize=${FRUGAL_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FRUGAL_SANITIZE})
endif()
# Lets tests forbid heap allocation in Eigen (Eigen::internal::set_is_malloc_allowed(false));
# costs one flag check per allocation, which hot paths do not make anyway.
add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(tinyxml2 REQUIRED)

# Where the robot models and the test data live (both in the project), compiled in as defaults
# (both can be overridden at run time: --robot, FRUGAL_TESTDATA).
set(FRUGAL_MODELS_DIR "${CMAKE_SOURCE_DIR}/models")
set(FRUGAL_TESTDATA_DIR "${CMAKE_SOURCE_DIR}/tests/qp/data")

# One library per layer; dependencies point one way:
#   qp (Eigen only)   model (MuJoCo)   sim (MuJoCo, model's description)
#   control -> qp, model      experiment -> control, sim
# Each layer is compiled once, into an OBJECT library (position-independent code), whose objects make
# both its static library frugal_<layer> (libfrugal_<layer>.a) and its shared one frugal_<layer>_shared
# (libfrugal_<layer>.so); a shared layer links the shared layers below it (docs/library.md).
include(GNUInstallDirs)
set(FRUGAL_LAYERS qp model sim control experiment)
function(frugal_layer name)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(frugal_${name}_objects OBJECT ${srcs})
  set_target_properties(frugal_${name}_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(frugal_${name} STATIC $<TARGET_OBJECTS:frugal_${name}_objects>)
  add_library(frugal_${name}_shared SHARED $<TARGET_OBJECTS:frugal_${name}_objects>)
  add_library(frugal::${name} ALIAS frugal_${name})
  add_library(frugal::${name}_shared ALIAS frugal_${name}_shared)
  set_target_properties(frugal_${name} PROPERTIES EXPORT_NAME ${name})
  # SONAME libfrugal_<layer>.so.0.1: before 1.0 every minor version may change the ABI. Installed
  # side by side in lib/, each finds the layers it needs beside itself ($ORIGIN).
  set_target_properties(frugal_${name}_shared PROPERTIES OUTPUT_NAME frugal_${name} EXPORT_NAME ${name}_shared
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}
    INSTALL_RPATH "$ORIGIN")
  foreach(t frugal_${name}_objects frugal_${name} frugal_${name}_shared)
    # Installed headers keep their src/ paths under include/frugal (#include "qp/solver.hpp").
    target_include_directories(${t} PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/frugal>)
    # Build-tree defaults only: an installed library finds its models at run time (model::models_dir()).
    target_compile_definitions(${t} PUBLIC $<BUILD_INTERFACE:FRUGAL_MODELS_DIR="${FRUGAL_MODELS_DIR}"
      FRUGAL_TESTDATA_DIR="${FRUGAL_TESTDATA_DIR}">)
  endforeach()
endfunction()

# A layer's dependencies: LAYERS (frugal layers below it: the static library links their static
# libraries, the shared one their shared ones), PUBLIC and PRIVATE (other libraries, for all three).
function(frugal_layer_link name)
  cmake_parse_arguments(arg "" "" "LAYERS;PUBLIC;PRIVATE" ${ARGN})
  set(objects_layers)
  set(static_layers)
  set(shared_layers)
  foreach(l ${arg_LAYERS})
    list(APPEND objects_layers frugal_${l}_objects)
    list(APPEND static_layers frugal_${l})
    list(APPEND shared_layers frugal_${l}_shared)
  endforeach()
  # The objects take the usage requirements only (an object library has no link step).
  target_link_libraries(frugal_${name}_objects PUBLIC ${objects_layers} ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  target_link_libraries(frugal_${name} PUBLIC ${static_layers} ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  target_link_libraries(frugal_${name}_shared PUBLIC ${shared_layers} ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  # Every symbol a shared layer uses comes from the libraries it names (a missing dependency fails
  # here, not in a user's link). Not under a sanitizer: its run time joins at the executable's link.
  if(NOT FRUGAL_SANITIZE)
    target_link_options(frugal_${name}_shared PRIVATE LINKER:--no-undefined)
  endif()
endfunction()

foreach(layer ${FRUGAL_LAYERS})
  frugal_layer(${layer})
endforeach()
frugal_layer_link(qp PUBLIC Eigen3::Eigen)
frugal_layer_link(model PUBLIC Eigen3::Eigen PRIVATE mujoco::mujoco nlohmann_json::nlohmann_json tinyxml2::tinyxml2)
frugal_layer_link(sim LAYERS model PUBLIC Eigen3::Eigen PRIVATE mujoco::mujoco OpenGL::EGL OpenGL::OpenGL PNG::PNG)
frugal_layer_link(control LAYERS qp model PUBLIC Eigen3::Eigen)
frugal_layer_link(experiment LAYERS control sim
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)

# The command-line tool: build/frugal
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/frugal/*.cpp)
add_executable(frugal ${app_srcs})
target_link_libraries(frugal PRIVATE frugal_experiment CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
set_target_properties(frugal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Tests mirror src/: tests/<layer>/*.cpp -> test_<layer>
enable_testing()
include(GoogleTest)
foreach(layer qp model sim control experiment)
  file(GLOB_RECURSE tsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${layer}/*.cpp)
  if(tsrcs)
    add_executable(test_${layer} ${tsrcs})
    # Each layer's tests link that layer only, so a layer can be built and tested on its own.
    target_link_libraries(test_${layer} PRIVATE frugal_${layer} GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt)
    target_include_directories(test_${layer} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
    target_compile_definitions(test_${layer} PRIVATE
      FRUGAL_BINARY_DIR="${CMAKE_BINARY_DIR}" FRUGAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    # NO_PRETTY_VALUES: ctest names parameterized tests by their label only, not by a dump of the
    # parameter (which made names of ~300 characters, and ctest pads every line to the longest).
    gtest_discover_tests(test_${layer} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES TIMEOUT 1200)
  endif()
endforeach()
# The end-to-end study test runs the CLI.
add_dependencies(test_experiment frugal)
# A study sharded over GNU parallel (and the Slurm scripts) composes to the unsharded summary.
add_test(NAME experiment.shard_parallel COMMAND ${CMAKE_SOURCE_DIR}/tests/experiment/shard_parallel.sh
         ${CMAKE_SOURCE_DIR} $<TARGET_FILE:frugal>)
set_tests_properties(experiment.shard_parallel PROPERTIES TIMEOUT 600)
# Every kind of CLI command on the second robot (models/kid), end to end (docs/kid.md).
add_test(NAME cli.kid COMMAND ${CMAKE_SOURCE_DIR}/tests/cli/kid.sh ${CMAKE_SOURCE_DIR} $<TARGET_FILE:frugal>)
set_tests_properties(cli.kid PROPERTIES TIMEOUT 600)

# Benchmarks: bench/bench_<name>.cpp -> bench_<name>
file(GLOB bsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/bench_*.cpp)
foreach(b ${bsrcs})
  get_filename_component(bname ${b} NAME_WE)
  add_executable(${bname} ${b})
  string(REPLACE "bench_" "frugal_" blib ${bname})
  if(NOT TARGET ${blib})
    set(blib frugal_experiment)
  endif()
  target_link_libraries(${bname} PRIVATE ${blib} benchmark::benchmark)
  # Recorded data the benchmarks read (bench/data; FRUGAL_BENCHDATA overrides it at run time).
  target_compile_definitions(${bname} PRIVATE FRUGAL_BENCHDATA_DIR="${CMAKE_SOURCE_DIR}/bench/data")
  set_target_properties(${bname} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
endforeach()
# bench_control's LoopPeriod runs the controller inside the closed loop (scenario and simulator).
target_link_libraries(bench_control PRIVATE frugal_experiment)
# Measurements (the benchmarks, the solver A/B, the benchmark survey) run from `make bench`
# (scripts/bench.sh), not from ctest: `make test` checks features. One tool test checks a feature:
# scripts/bench_ab.py reads Google Benchmark's counters with their units (a fake benchmark binary).
add_test(NAME tools.bench_ab_units COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/tools/test_bench_ab.py)

# cmake --install: libraries, headers, CLI, models, CMake package and pkg-config (docs/library.md).
include(cmake/install.cmake)

# Python bindings: build/python/frugal*.so (PYTHONPATH=build/python), installed to the Python
# site directory under the prefix; tests/python run with Debian's /usr/bin/python3.
include(python/python.cmake)
