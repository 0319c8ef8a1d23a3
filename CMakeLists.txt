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
option(INTRUDE_MPI "Build the OpenMPI exchange and its tests (issue 30); off, nothing needs MPI" OFF)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)

set(INTRUDE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)

# One library per layer (shared/DESIGN.md, docs/architecture.md), each compiled against an
# include folder that holds only the layers it may use: an include that points up a layer does
# not compile. Engine and contact headers are templates compiled where they are included, so a
# layer that includes them also sees what they include (protocol sees neighbor through engine).
set(INTRUDE_LAYERS core geometry contact neighbor engine io analysis protocol app)
set(INTRUDE_LAYER_USES_core core)
set(INTRUDE_LAYER_USES_geometry geometry core)
set(INTRUDE_LAYER_USES_contact contact core)
set(INTRUDE_LAYER_USES_neighbor neighbor core)
set(INTRUDE_LAYER_USES_engine engine contact neighbor geometry core)
set(INTRUDE_LAYER_USES_io io contact geometry core)
set(INTRUDE_LAYER_USES_analysis analysis geometry core)
set(INTRUDE_LAYER_USES_protocol protocol engine analysis io contact neighbor geometry core)
set(INTRUDE_LAYER_USES_app app protocol engine analysis io contact neighbor geometry core)
set(INTRUDE_LAYER_LINKS_geometry core)
set(INTRUDE_LAYER_LINKS_contact core)
set(INTRUDE_LAYER_LINKS_neighbor core)
set(INTRUDE_LAYER_LINKS_engine contact neighbor geometry)
set(INTRUDE_LAYER_LINKS_io contact geometry)
set(INTRUDE_LAYER_LINKS_analysis geometry)
set(INTRUDE_LAYER_LINKS_protocol engine analysis io)
set(INTRUDE_LAYER_LINKS_app protocol)
foreach(layer ${INTRUDE_LAYERS})
  set(view ${CMAKE_BINARY_DIR}/layer_include/${layer})
  file(MAKE_DIRECTORY ${view})
  foreach(used ${INTRUDE_LAYER_USES_${layer}})
    if(NOT EXISTS ${view}/${used})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${used} ${view}/${used} SYMBOLIC)
    endif()
  endforeach()
  file(GLOB layer_sources CONFIGURE_DEPENDS src/${layer}/*.cpp)
  if(layer_sources)
    add_library(intrude_${layer} STATIC ${layer_sources})
    target_include_directories(intrude_${layer} PRIVATE ${view})
    target_compile_options(intrude_${layer} PRIVATE ${INTRUDE_WARNINGS})
    # No errno from sqrt: lets the compiler use the instruction alone and vectorise the contact law.
    target_compile_options(intrude_${layer} PUBLIC -fno-math-errno)
    # No fused multiply-adds but those the code asks for (std::fma, intrinsics): the compiler's
    # own contractions follow the CPU it tunes for, and -march=native then gave other bits on
    # another machine (docs/reliability.md); without them the outputs are the same bytes on
    # every AVX-512 machine.
    target_compile_options(intrude_${layer} PUBLIC -ffp-contract=off)
    if(INTRUDE_NATIVE)
      target_compile_options(intrude_${layer} PUBLIC -march=native)
    endif()
    target_link_libraries(intrude_${layer} PUBLIC OpenMP::OpenMP_CXX fmt::fmt nlohmann_json::nlohmann_json
                          tomlplusplus::tomlplusplus CLI11::CLI11)
  else()
    add_library(intrude_${layer} INTERFACE)
  endif()
  foreach(lower ${INTRUDE_LAYER_LINKS_${layer}})
    if(layer_sources)
      target_link_libraries(intrude_${layer} PUBLIC intrude_${lower})
    else()
      target_link_libraries(intrude_${layer} INTERFACE intrude_${lower})
    endif()
  endforeach()
endforeach()
target_compile_definitions(intrude_app PRIVATE INTRUDE_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/report/intrude_report.py")

# The exchange over OpenMPI (src/mpi/): a transport beside the layers, which sees the engine's
# Exchange interface and nothing above it.
if(INTRUDE_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(view ${CMAKE_BINARY_DIR}/layer_include/mpi)
  file(MAKE_DIRECTORY ${view})
  foreach(used mpi engine contact neighbor geometry core)
    if(NOT EXISTS ${view}/${used})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${used} ${view}/${used} SYMBOLIC)
    endif()
  endforeach()
  add_library(intrude_mpi STATIC src/mpi/mpi_exchange.cpp)
  target_include_directories(intrude_mpi PRIVATE ${view})
  target_compile_options(intrude_mpi PRIVATE ${INTRUDE_WARNINGS})
  target_link_libraries(intrude_mpi PUBLIC intrude_engine MPI::MPI_CXX)
endif()

# The build's provenance (core/build_info.hpp): written at every build from git, so that the
# commit and its -dirty mark are those of the build, not of the last configure.
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
set(INTRUDE_BUILD_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}")
if(INTRUDE_NATIVE)
  string(APPEND INTRUDE_BUILD_FLAGS " -march=native")
endif()
string(APPEND INTRUDE_BUILD_FLAGS " -fno-math-errno -ffp-contract=off")
string(STRIP "${INTRUDE_BUILD_FLAGS}" INTRUDE_BUILD_FLAGS)
set(INTRUDE_BUILD_INFO ${CMAKE_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(intrude_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${INTRUDE_BUILD_INFO} -DVERSION=${PROJECT_VERSION}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}" "-DFLAGS=${INTRUDE_BUILD_FLAGS}"
          -P ${PROJECT_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${INTRUDE_BUILD_INFO}
  COMMENT "build info")
target_sources(intrude_core PRIVATE ${INTRUDE_BUILD_INFO})
add_dependencies(intrude_core intrude_build_info)
# Everything, for the programs, tests, benchmarks and fuzzers, which may include any layer.
add_library(intrude_lib INTERFACE)
target_include_directories(intrude_lib INTERFACE src)
target_link_libraries(intrude_lib INTERFACE intrude_app)

# Large blocks on transparent huge pages (src/cli/huge_page_allocation.cpp): linked into the
# programs, not the library, so that other programs using the library keep their allocator.
set(INTRUDE_ALLOCATION_SOURCE ${PROJECT_SOURCE_DIR}/src/cli/huge_page_allocation.cpp)
add_executable(intrude src/cli/main.cpp ${INTRUDE_ALLOCATION_SOURCE})
target_compile_options(intrude PRIVATE ${INTRUDE_WARNINGS})
target_link_libraries(intrude PRIVATE intrude_lib)
if(INTRUDE_MPI)
  # `mpirun -np N intrude run ...` splits each run over the ranks (src/cli/main.cpp).
  target_compile_definitions(intrude PRIVATE INTRUDE_MPI)
  target_link_libraries(intrude PRIVATE intrude_mpi)
endif()

if(INTRUDE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(INTRUDE_MPI)
    add_subdirectory(tests/mpi)
  endif()
endif()
if(INTRUDE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(INTRUDE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# Installed like a tool: the program, the report's scripts (which the installed intrude finds
# beside itself, app/report_command.cpp), the examples and the docs; and a Debian package
# (scripts/test-package builds, installs, runs and removes it).
install(TARGETS intrude RUNTIME DESTINATION bin)
install(DIRECTORY report/ DESTINATION share/intrude/report FILES_MATCHING PATTERN "*.py")
install(DIRECTORY examples/ DESTINATION share/intrude/examples)
install(DIRECTORY docs/ DESTINATION share/doc/intrude FILES_MATCHING PATTERN "*.md")
install(FILES README.md DESTINATION share/doc/intrude)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME intrude)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Discrete-element simulation of objects driven into granular beds")
set(CPACK_PACKAGE_CONTACT "intrude developers <intrude@localhost>")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3, python3-numpy, python3-matplotlib")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
include(CPack)

