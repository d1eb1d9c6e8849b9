#pragma once
// One member runner for everything that runs independent models: sweeps, ensembles, the
// finite-difference Jacobians of the estimation, twin truths. Members are distributed over MPI
// ranks (when the program was launched by mpirun) and, within a rank, over std::threads; every
// rank receives every member's result, in member order, so what a caller computes from them does
// not depend on where a member ran.
//
// A member is a function of its index that returns its result as bytes (MemberPayload helpers
// pack doubles and text). A member that throws is reported with its message; the others finish.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace seaice {

// MPI for the whole program: initialised by the first MpiSession when the process was started by
// mpirun (OMPI_COMM_WORLD_SIZE or PMI_SIZE set), finalised when it ends. Without mpirun nothing
// is initialised and the program is one rank of one.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  static bool active();  // MPI was initialised by an MpiSession
  static int rank();     // 0 without MPI
  static int size();     // 1 without MPI

 private:
  bool owns_ = false;  // this session initialised MPI and finalises it
};

struct MemberResult {
  bool ok = false;
  std::string error;          // the exception's message when !ok
  std::string payload;        // the member's bytes when ok
  double wall_seconds = 0.0;  // s, on the rank that ran it
  int rank = 0;               // where it ran (reported, never used for results)
};

struct MemberRunnerOptions {
  int threads = 1;      // std::threads per rank running members at once (>= 1)
  bool use_mpi = true;  // distribute over ranks when MpiSession::active()
  bool IsValid(std::string* error) const;
};

class MemberRunner {
 public:
  explicit MemberRunner(MemberRunnerOptions options = {});
  // Runs member(i) for i in [0, count): member i on rank i % size, threads of a rank taking its
  // members in order. Collective under MPI: every rank must call it with the same count. Returns
  // every member's result on every rank.
  std::vector<MemberResult> run(std::size_t count,
                                const std::function<std::string(std::size_t)>& member) const;
  const MemberRunnerOptions& options() const { return options_; }

 private:
  MemberRunnerOptions options_;
};

// Packing of member results.
std::string packDoubles(const std::vector<double>& values);
std::vector<double> unpackDoubles(const std::string& payload);  // throws on a bad length

}  // namespace seaice
