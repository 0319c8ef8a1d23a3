# The decomposed engine over OpenMPI ranks (tests/mpi/decomposed_engine_mpi.cpp), built only
# with -DINTRUDE_MPI=ON (scripts/test-mpi). Ranks oversubscribe the cores; their threads sleep
# at barriers, so that ranks sharing a core do not starve each other.
add_executable(intrude_mpi_tests decomposed_engine_mpi.cpp)
target_include_directories(intrude_mpi_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(intrude_mpi_tests PRIVATE ${INTRUDE_WARNINGS})
target_link_libraries(intrude_mpi_tests PRIVATE intrude_mpi)
set(mpi_run ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root ${MPIEXEC_NUMPROC_FLAG})
foreach(case 1:1:10:6 2:1:10:6 3:1:10:6 4:1:10:6 2:2:20:12)
  string(REPLACE ":" ";" p ${case})
  list(GET p 0 ranks)
  list(GET p 1 threads)
  list(GET p 2 nx)
  list(GET p 3 layers)
  add_test(NAME mpi_decomposed_${ranks}ranks_${threads}threads COMMAND ${mpi_run} ${ranks} $<TARGET_FILE:intrude_mpi_tests> ${threads} ${nx} ${layers})
  set_tests_properties(mpi_decomposed_${ranks}ranks_${threads}threads PROPERTIES LABELS mpi TIMEOUT 600 ENVIRONMENT OMP_WAIT_POLICY=passive)
endforeach()
# `mpirun -np N intrude run` against one rank (tests/mpi/run_over_ranks.sh).
foreach(case 2:1 3:1 4:1 2:2)
  string(REPLACE ":" ";" p ${case})
  list(GET p 0 ranks)
  list(GET p 1 threads)
  add_test(NAME mpi_run_${ranks}ranks_${threads}threads
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_over_ranks.sh $<TARGET_FILE:intrude> ${mpi_run} -- ${ranks} ${threads})
  set_tests_properties(mpi_run_${ranks}ranks_${threads}threads PROPERTIES LABELS mpi TIMEOUT 900 ENVIRONMENT OMP_WAIT_POLICY=passive)
endforeach()
# Over TCP, the transport of a job across nodes: the engine and `intrude run` on 3 ranks.
set(mpi_run_tcp ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root --mca btl tcp,self ${MPIEXEC_NUMPROC_FLAG})
add_test(NAME mpi_decomposed_3ranks_tcp COMMAND ${mpi_run_tcp} 3 $<TARGET_FILE:intrude_mpi_tests> 1 10 6)
add_test(NAME mpi_run_3ranks_tcp COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_over_ranks.sh $<TARGET_FILE:intrude> ${mpi_run_tcp} -- 3 1)
set_tests_properties(mpi_decomposed_3ranks_tcp mpi_run_3ranks_tcp PROPERTIES LABELS mpi TIMEOUT 900 ENVIRONMENT OMP_WAIT_POLICY=passive)
# kill -9 of one rank: the job ends, its last checkpoint resumes on 2 ranks to the same bytes.
add_test(NAME mpi_run_kill_one_rank COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_one_rank.sh $<TARGET_FILE:intrude> ${mpi_run})
set_tests_properties(mpi_run_kill_one_rank PROPERTIES LABELS mpi TIMEOUT 900 ENVIRONMENT OMP_WAIT_POLICY=passive)
