# The MPI tests run the command under mpirun when the build has MPI (COHANDLE_WITH_MPI).
if(COHANDLE_WITH_MPI AND COHANDLE_MPIEXEC)
  target_compile_definitions(test_scale PRIVATE COHANDLE_MPIEXEC="${COHANDLE_MPIEXEC}")
endif()
