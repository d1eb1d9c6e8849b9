#include "seaice/assimilation/member_runner.h"

#include <mpi.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <thread>

namespace seaice {

namespace {

bool launchedByMpirun() {
  // OpenMPI's mpirun sets OMPI_COMM_WORLD_SIZE; PMI/PMIx launchers (srun, hydra) set these.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

bool mpiRunning() {
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  return initialised != 0 && finalised == 0;
}

// The byte layout of one result: index, ok, rank, wall time, then error and payload, each as a
// length and its bytes.
void appendBytes(std::string& out, const void* data, std::size_t size) {
  out.append(static_cast<const char*>(data), size);
}

void appendText(std::string& out, const std::string& text) {
  const std::uint64_t size = text.size();
  appendBytes(out, &size, sizeof size);
  out += text;
}

template <typename T>
T readValue(const std::string& in, std::size_t& at) {
  T value;
  if (at + sizeof(T) > in.size()) throw std::runtime_error("member results: truncated message");
  std::memcpy(&value, in.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

std::string readText(const std::string& in, std::size_t& at) {
  const auto size = readValue<std::uint64_t>(in, at);
  if (at + size > in.size()) throw std::runtime_error("member results: truncated message");
  std::string text = in.substr(at, size);
  at += size;
  return text;
}

}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  if (!launchedByMpirun() || mpiRunning()) return;
  int provided = 0;
  // Members run in std::threads, but only the calling thread talks to MPI.
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  owns_ = true;
}

MpiSession::~MpiSession() {
  if (owns_ && mpiRunning()) MPI_Finalize();
}

bool MpiSession::active() { return mpiRunning(); }

int MpiSession::rank() {
  if (!mpiRunning()) return 0;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  return rank;
}

int MpiSession::size() {
  if (!mpiRunning()) return 1;
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return size;
}

bool MemberRunnerOptions::IsValid(std::string* error) const {
  if (threads < 1) {
    if (error) *error = "member threads must be at least 1";
    return false;
  }
  return true;
}

MemberRunner::MemberRunner(MemberRunnerOptions options) : options_(options) {
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument(error);
}

std::vector<MemberResult> MemberRunner::run(
    std::size_t count, const std::function<std::string(std::size_t)>& member) const {
  const bool distributed = options_.use_mpi && MpiSession::active();
  const int rank = distributed ? MpiSession::rank() : 0;
  const int ranks = distributed ? MpiSession::size() : 1;

  std::vector<std::size_t> mine;
  for (std::size_t i = rank; i < count; i += ranks) mine.push_back(i);
  std::vector<MemberResult> results(count);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k = next++; k < mine.size(); k = next++) {
      const std::size_t i = mine[k];
      MemberResult& result = results[i];
      result.rank = rank;
      const auto begin = std::chrono::steady_clock::now();
      try {
        result.payload = member(i);
        result.ok = true;
      } catch (const std::exception& e) {
        result.error = e.what();
      } catch (...) {
        result.error = "unknown exception";
      }
      result.wall_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    }
  };
  const int threads = std::max(1, std::min<int>(options_.threads, static_cast<int>(mine.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& thread : pool) thread.join();
  if (ranks == 1) return results;

  // Every rank gets every result: pack this rank's, gather all.
  std::string local;
  for (std::size_t i : mine) {
    const MemberResult& r = results[i];
    const std::uint64_t index = i;
    const std::int32_t ok = r.ok ? 1 : 0, where = r.rank;
    appendBytes(local, &index, sizeof index);
    appendBytes(local, &ok, sizeof ok);
    appendBytes(local, &where, sizeof where);
    appendBytes(local, &r.wall_seconds, sizeof r.wall_seconds);
    appendText(local, r.error);
    appendText(local, r.payload);
  }
  if (local.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::runtime_error("member results: more than 2 GB on one rank");
  }
  const int local_size = static_cast<int>(local.size());
  std::vector<int> sizes(ranks), offsets(ranks, 0);
  MPI_Allgather(&local_size, 1, MPI_INT, sizes.data(), 1, MPI_INT, MPI_COMM_WORLD);
  long long total = 0;
  for (int r = 0; r < ranks; ++r) {
    offsets[r] = static_cast<int>(total);
    total += sizes[r];
  }
  if (total > std::numeric_limits<int>::max()) {
    throw std::runtime_error("member results: more than 2 GB in all");
  }
  std::string all(static_cast<std::size_t>(total), '\0');
  MPI_Allgatherv(local.data(), local_size, MPI_BYTE, all.data(), sizes.data(), offsets.data(),
                 MPI_BYTE, MPI_COMM_WORLD);
  std::size_t at = 0;
  while (at < all.size()) {
    const auto index = readValue<std::uint64_t>(all, at);
    if (index >= count) throw std::runtime_error("member results: bad member index");
    MemberResult& r = results[index];
    r.ok = readValue<std::int32_t>(all, at) != 0;
    r.rank = readValue<std::int32_t>(all, at);
    r.wall_seconds = readValue<double>(all, at);
    r.error = readText(all, at);
    r.payload = readText(all, at);
  }
  return results;
}

std::string packDoubles(const std::vector<double>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
}

std::vector<double> unpackDoubles(const std::string& payload) {
  if (payload.size() % sizeof(double) != 0) {
    throw std::runtime_error("member result: " + std::to_string(payload.size()) +
                             " bytes is not a whole number of doubles");
  }
  std::vector<double> values(payload.size() / sizeof(double));
  if (!values.empty()) std::memcpy(values.data(), payload.data(), payload.size());
  return values;
}

}  // namespace seaice
