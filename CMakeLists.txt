cmake_minimum_required(VERSION 3.18...3.31)
project(remeshbench_core LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
# nanobind comes from PyPI (a build requirement), so ask the interpreter where its CMake files are.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Every .cpp in cpp/ is part of the core; one file per topic, so adding one needs no edit here.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*.cpp)
nanobind_add_module(_core NB_STATIC ${CORE_SOURCES})
target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
target_link_libraries(_core PRIVATE Threads::Threads)
# -ffp-contract=off: no fused multiply-add, so results do not depend on how the compiler
# schedules arithmetic (determinism across builds of the same source on one machine).
target_compile_options(_core PRIVATE -O3 -ffp-contract=off -Wall -Wextra -Wno-unused-parameter)

install(TARGETS _core LIBRARY DESTINATION remeshbench)
