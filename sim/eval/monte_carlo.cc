#include "sim/eval/monte_carlo.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

namespace noisevo::eval {

void ParallelFor(long n, const ParallelOptions& options, const std::function<void(long)>& job) {
  if (n <= 0) return;
  std::atomic<long> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto stopped = [&] { return failed.load() || (options.stop && options.stop()); };
  const auto worker = [&] {
    for (long i; !stopped() && (i = next++) < n;) {
      try {
        job(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
      ++done;
    }
  };
  const int threads = static_cast<int>(std::clamp<long>(options.threads, 1, n));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  // The calling thread reports progress until every job has run or the run stopped (a worker that sees the stop
  // finishes its job first, so this waits for the threads below, not for `done`).
  for (long last = -1; done < n && !stopped();) {
    if (options.progress && done != last) options.progress(last = done);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (std::thread& t : pool) t.join();
  if (options.progress) options.progress(done);
  if (failure) std::rethrow_exception(failure);
}

std::vector<std::vector<StereoMatch>> SimulateTrialPairs(const sim::SequenceSimulator& simulator, std::uint64_t trial) {
  std::vector<std::vector<StereoMatch>> pairs(simulator.num_frames());
  for (int k = 1; k < simulator.num_frames(); ++k) pairs[k] = simulator.SimulatePair(k, trial).matches;
  return pairs;
}

VoResult RunVoOnPairs(const std::vector<std::vector<StereoMatch>>& pairs, const StereoRig& rig, const VoConfig& config,
                      std::uint64_t trial) {
  return RunVo(static_cast<int>(pairs.size()) + 1, [&](int k) { return pairs[k - 1]; }, rig, config, {}, trial);
}

VoResult RunVoOnTrial(const sim::SequenceSimulator& simulator, const VoConfig& config, std::uint64_t trial,
                      const std::vector<std::vector<StereoMatch>>* pairs) {
  const auto load = [&](int k) { return pairs ? (*pairs)[k] : simulator.SimulatePair(k, trial).matches; };
  return RunVo(simulator.num_frames(), load, simulator.nominal_rig(), config, {}, trial);
}

}  // namespace noisevo::eval
