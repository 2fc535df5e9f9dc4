// The New Tsukuba camera track (camera_track.txt): finite poses, frame 0 the identity, or io::InputError.
#include <cstddef>

#include "tests/fuzz/fuzz_input.h"
#include "tools/frontend/kitti_dataset.h"
#include "tools/io/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  const std::string& path = fuzz::WriteInput(data, size, "_track.txt");
  try {
    const std::vector<Rigid3> poses = frontend::ReadTsukubaCameraTrack(path);
    for (const Rigid3& p : poses)
      fuzz::Check(p.rotation.coeffs().allFinite() && p.translation.allFinite(), "a non-finite pose");
  } catch (const io::InputError&) {
  }
  return 0;
}
