find_package(benchmark REQUIRED)

add_executable(intrude_bench_step step_benchmark.cpp ${INTRUDE_ALLOCATION_SOURCE})
target_compile_options(intrude_bench_step PRIVATE ${INTRUDE_WARNINGS})
target_compile_definitions(intrude_bench_step PRIVATE INTRUDE_BENCH_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_link_libraries(intrude_bench_step PRIVATE intrude_lib benchmark::benchmark)

# The roofline's ceilings: memory bandwidth (a STREAM-like triad) and peak FMA rate.
add_executable(intrude_machine_ceilings machine_ceilings.cpp)
target_compile_options(intrude_machine_ceilings PRIVATE ${INTRUDE_WARNINGS} -O3 -march=native -ffp-contract=off)
target_link_libraries(intrude_machine_ceilings PRIVATE OpenMP::OpenMP_CXX)
