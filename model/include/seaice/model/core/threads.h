#pragma once
// Thread counts as instance data: each Model passes its own count to its OpenMP loops
// (num_threads clauses), so models with different counts can run side by side in one process.

namespace seaice {

// `requested` if positive, else OpenMP's default for a new parallel region (OMP_NUM_THREADS,
// else the cores). Throws std::invalid_argument for a negative count.
int resolvedThreadCount(int requested);

}  // namespace seaice
