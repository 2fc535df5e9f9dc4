// calib.txt and poses files: the first byte chooses the reader, the rest is the file. ReadCalib returns a rig
// with a finite positive focal length and baseline and an image of at least 1 x 1 px; ReadPoses returns
// finite rotations; otherwise io::InputError.
#include <cmath>
#include <cstddef>

#include "tests/fuzz/fuzz_input.h"
#include "tools/io/input_error.h"
#include "tools/io/kitti_files.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  if (size == 0) return 0;
  const bool calib = data[0] & 1;
  const std::string& path = fuzz::WriteInput(data + 1, size - 1, calib ? "_calib.txt" : "_poses.txt");
  try {
    if (calib) {
      const StereoRig r = io::ReadCalib(path);
      fuzz::Check(std::isfinite(r.f) && r.f > 0 && std::isfinite(r.baseline) && r.baseline > 0, "bad rig");
      fuzz::Check(r.width >= 1 && r.height >= 1, "an image smaller than 1 px");
    } else {
      for (const Rigid3& p : io::ReadPoses(path))
        fuzz::Check(p.rotation.coeffs().allFinite() && p.translation.allFinite(), "a non-finite pose");
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
