# Benchmarks: stand-alone executables timing solver pieces; each prints a table and can write JSON.
add_executable(aprsph-bench-apr apr_bench.cpp)
target_link_libraries(aprsph-bench-apr PRIVATE aprsph_solver)
add_executable(aprsph-bench-timestep timestep_bench.cpp)
target_link_libraries(aprsph-bench-timestep PRIVATE aprsph_solver)
if(APRSPH_WITH_MPI)
  # 3D Sod over mpiexec's processes: time per particle-step, exchange share, ghosts, bytes sent.
  add_executable(aprsph-bench-mpi mpi_bench.cpp)
  target_link_libraries(aprsph-bench-mpi PRIVATE aprsph_problems aprsph_verification MPI::MPI_CXX)
endif()
