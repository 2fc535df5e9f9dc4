// EuRoC sensor.yaml: ReadEurocCamera returns a camera with positive focal lengths, finite distortion and a
// resolution in [1, 100000] px, or throws io::InputError naming the file.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>

#include "tests/fuzz/fuzz_input.h"
#include "tools/frontend/euroc_dataset.h"
#include "tools/io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  // The reader takes a camera folder holding sensor.yaml, as OpenEurocSequence passes it.
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const std::string d = std::string(tmp ? tmp : "/tmp") + "/noisevo_fuzz_euroc_" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  {
    std::ofstream out(dir + "/sensor.yaml", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const frontend::EurocCamera c = frontend::ReadEurocCamera(dir);
    fuzz::Check(c.fu > 0 && c.fv > 0 && std::isfinite(c.fu) && std::isfinite(c.fv), "a focal length not > 0");
    fuzz::Check(std::isfinite(c.cu) && std::isfinite(c.cv) && std::isfinite(c.k1) && std::isfinite(c.k2) &&
                    std::isfinite(c.p1) && std::isfinite(c.p2),
                "a coefficient that is not finite");
    fuzz::Check(c.width >= 1 && c.width <= 100000 && c.height >= 1 && c.height <= 100000, "a resolution out of range");
    fuzz::Check(c.body_from_camera.allFinite(), "T_BS not finite");
  } catch (const io::InputError&) {
  }
  return 0;
}
