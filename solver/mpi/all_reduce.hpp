// One value reduced over the processes of a communicator, for the types the solver reduces.
#pragma once
#include <mpi.h>

namespace aprsph {

template <class T>
MPI_Datatype mpi_type();
template <>
inline MPI_Datatype mpi_type<double>() { return MPI_DOUBLE; }
template <>
inline MPI_Datatype mpi_type<long>() { return MPI_LONG; }
template <>
inline MPI_Datatype mpi_type<int>() { return MPI_INT; }

// x combined over every process of comm with op (MPI_SUM, MPI_MAX, MPI_MIN), on every process.
template <class T>
T all_reduce(T x, MPI_Op op, MPI_Comm comm = MPI_COMM_WORLD) {
  MPI_Allreduce(MPI_IN_PLACE, &x, 1, mpi_type<T>(), op, comm);
  return x;
}

}  // namespace aprsph
