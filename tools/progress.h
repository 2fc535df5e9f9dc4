// Progress of a long run on stderr: a bar with an ETA on a terminal, plain periodic lines otherwise (logs,
// CI).
#pragma once

#include <chrono>
#include <string>

namespace noisevo::cli {

class Progress {
 public:
  Progress(std::string what, long total);
  void Update(long done);  // call as work completes; cheap when nothing is printed
  void Finish();

 private:
  std::string what_;
  long total_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace noisevo::cli
