#include "seaice/model/core/threads.h"

#include <omp.h>

#include <stdexcept>
#include <string>

namespace seaice {

int resolvedThreadCount(int requested) {
  if (requested < 0) {
    throw std::invalid_argument("thread count " + std::to_string(requested) + " is negative");
  }
  return requested > 0 ? requested : omp_get_max_threads();
}

}  // namespace seaice
