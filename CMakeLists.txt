cmake_minimum_required(VERSION 3.25)
project(intrude VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(INTRUDE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(INTRUDE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(INTRUDE_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(INTRUDE_BUILD_FUZZERS "Build the libFuzzer targets (clang; use the fuzz preset)" OFF)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)

set(INTRUDE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

file(GLOB_RECURSE INTRUDE_LIB_SOURCES CONFIGURE_DEPENDS
     src/core/*.cpp src/contact/*.cpp src/geometry/*.cpp src/neighbor/*.cpp
     src/engine/*.cpp src/analysis/*.cpp src/io/*.cpp src/protocol/*.cpp src/app/*.cpp)
add_library(intrude_lib STATIC ${INTRUDE_LIB_SOURCES})
target_include_directories(intrude_lib PUBLIC src)
target_compile_definitions(intrude_lib PRIVATE INTRUDE_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/report/intrude_report.py")
target_compile_options(intrude_lib PRIVATE ${INTRUDE_WARNINGS})
# No errno from sqrt: lets the compiler use the instruction alone and vectorise the contact law.
target_compile_options(intrude_lib PUBLIC -fno-math-errno)
target_link_libraries(intrude_lib PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json
                      tomlplusplus::tomlplusplus CLI11::CLI11)
if(INTRUDE_NATIVE)
  target_compile_options(intrude_lib PUBLIC -march=native)
endif()

# Large blocks on transparent huge pages (src/cli/huge_page_allocation.cpp): linked into the
# programs, not the library, so that other programs using the library keep their allocator.
set(INTRUDE_ALLOCATION_SOURCE ${PROJECT_SOURCE_DIR}/src/cli/huge_page_allocation.cpp)
add_executable(intrude src/cli/main.cpp ${INTRUDE_ALLOCATION_SOURCE})
target_compile_options(intrude PRIVATE ${INTRUDE_WARNINGS})
target_link_libraries(intrude PRIVATE intrude_lib)

if(INTRUDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(INTRUDE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(INTRUDE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
