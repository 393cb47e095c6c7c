# frugal's examples, built against an installed frugal:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build-examples
# (tests/install/examples.sh does this in make test, once per link mode; docs/library.md explains
# each example).
cmake_minimum_required(VERSION 3.20)
project(frugal_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(frugal 0.1 CONFIG REQUIRED)

# Every layer comes as frugal::<layer> (libfrugal_<layer>.a, linked into the program) and as
# frugal::<layer>_shared (libfrugal_<layer>.so, loaded at run time); both have the same headers and flags.
option(FRUGAL_EXAMPLES_SHARED "Link frugal's shared libraries (frugal::<layer>_shared) instead of the static ones" OFF)
set(link "")
if(FRUGAL_EXAMPLES_SHARED)
  set(link _shared)
endif()

add_executable(solve_qp solve_qp.cpp)
target_link_libraries(solve_qp PRIVATE frugal::qp${link})              # the solver alone: Eigen, no MuJoCo
add_executable(keep_factorization keep_factorization.cpp)
target_link_libraries(keep_factorization PRIVATE frugal::qp${link})
add_executable(controller_loop controller_loop.cpp)
target_link_libraries(controller_loop PRIVATE frugal::control${link} frugal::sim${link})
add_executable(other_robot other_robot.cpp)
target_link_libraries(other_robot PRIVATE frugal::control${link} frugal::sim${link})
# The robots of this install (other_robot's default argument).
target_compile_definitions(other_robot PRIVATE FRUGAL_EXAMPLE_MODELS_DIR="${frugal_MODELS_DIR}")
