/* MPI ping-pong between ranks 0 and 1: one-way latency and bandwidth for messages of 8 B to
 * 4 MB, the calibration of the communication model in sim/dem/DESIGN-MPI.md.
 * Build and run: mpicc -O2 pingpong.c -o pingpong && mpirun -np 2 ./pingpong
 * (as root: OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1). Prints bytes, one-way
 * time in microseconds (median of 7 rounds of `reps` round trips) and MB/s. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int compare(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size != 2) {
    if (rank == 0) fprintf(stderr, "pingpong: run with exactly 2 ranks\n");
    MPI_Finalize();
    return 2;
  }
  const size_t max_bytes = 4u << 20;
  char* buf = malloc(max_bytes);
  memset(buf, 1, max_bytes);
  if (rank == 0) printf("%10s %14s %12s\n", "bytes", "one_way_us", "MB_per_s");
  for (size_t bytes = 8; bytes <= max_bytes; bytes *= 8) {
    const int reps = bytes < 65536 ? 2000 : 50;
    double t[7];
    for (int round = 0; round < 7; ++round) {
      MPI_Barrier(MPI_COMM_WORLD);
      const double t0 = MPI_Wtime();
      for (int r = 0; r < reps; ++r) {
        if (rank == 0) {
          MPI_Send(buf, (int)bytes, MPI_CHAR, 1, 0, MPI_COMM_WORLD);
          MPI_Recv(buf, (int)bytes, MPI_CHAR, 1, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        } else {
          MPI_Recv(buf, (int)bytes, MPI_CHAR, 0, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          MPI_Send(buf, (int)bytes, MPI_CHAR, 0, 0, MPI_COMM_WORLD);
        }
      }
      t[round] = (MPI_Wtime() - t0) / (2.0 * reps);
    }
    qsort(t, 7, sizeof t[0], compare);
    if (rank == 0) printf("%10zu %14.3f %12.1f\n", bytes, 1e6 * t[3], (double)bytes / t[3] / 1e6);
  }
  free(buf);
  MPI_Finalize();
  return 0;
}
