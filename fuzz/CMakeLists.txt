# libFuzzer targets. They need clang and sources built with -fsanitize=fuzzer-no-link (the
# `fuzz` preset); scripts/fuzz-short and scripts/fuzz-long build and run them. They link only
# the parsers and what those use, so a fuzz build does not compile the engine.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "INTRUDE_BUILD_FUZZERS needs clang (cmake --preset fuzz)")
endif()
add_library(intrude_fuzz_io STATIC
  ${PROJECT_SOURCE_DIR}/src/io/scenario.cpp
  ${PROJECT_SOURCE_DIR}/src/io/impact_spec.cpp
  ${PROJECT_SOURCE_DIR}/src/io/toml_section.cpp
  ${PROJECT_SOURCE_DIR}/src/io/path_table.cpp
  ${PROJECT_SOURCE_DIR}/src/io/csv_table.cpp
  ${PROJECT_SOURCE_DIR}/src/io/stl_reader.cpp
  ${PROJECT_SOURCE_DIR}/src/io/bed_checkpoint.cpp
  ${PROJECT_SOURCE_DIR}/src/io/run_checkpoint.cpp
  ${PROJECT_SOURCE_DIR}/src/io/checkpoint_codec.cpp
  ${PROJECT_SOURCE_DIR}/src/io/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/src/contact/materials.cpp
  ${PROJECT_SOURCE_DIR}/src/core/particles.cpp)
target_include_directories(intrude_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(intrude_fuzz_io PRIVATE ${INTRUDE_WARNINGS})
target_link_libraries(intrude_fuzz_io PUBLIC fmt::fmt tomlplusplus::tomlplusplus)
foreach(target scenario_fuzz checkpoint_fuzz run_checkpoint_fuzz)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE ${INTRUDE_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE intrude_fuzz_io)
endforeach()
