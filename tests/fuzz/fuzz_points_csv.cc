// Points file (scene.points_file): ReadScenePoints returns rows that keep the file's contract (pair >= 1, track >=
// -1, finite coordinates, an outlier on no track, one row of a track a pair, one point a track), and writing them
// reads back to the same rows; or it throws io::InputError naming the file and line.
#include <cstddef>
#include <fstream>
#include <map>

#include "tests/fuzz/fuzz_input.h"
#include "tools/io/input_error.h"
#include "tools/io/points_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, size_t size) {
  using namespace noisevo;
  const std::string& path = fuzz::WriteInput(data, size, ".csv");
  std::vector<sim::ScenePoint> points;
  try {
    points = io::ReadScenePoints(path);
  } catch (const io::InputError&) {
    return 0;
  }
  fuzz::Check(!points.empty(), "no rows but no error");
  std::map<std::int64_t, Eigen::Vector3d> point_of_track;
  for (const sim::ScenePoint& p : points) {
    fuzz::Check(p.pair >= 1 && p.track >= -1 && p.world.allFinite(), "a row outside the contract");
    fuzz::Check(p.track < 0 || p.kind == sim::OutlierKind::kNone, "an outlier on a track");
    if (p.track >= 0)
      fuzz::Check(point_of_track.emplace(p.track, p.world).first->second == p.world, "a track with two points");
  }
  const std::string again = path + ".again";
  std::ofstream(again, std::ios::binary | std::ios::trunc) << io::FormatScenePoints(points);
  const std::vector<sim::ScenePoint> back = io::ReadScenePoints(again);
  fuzz::Check(back.size() == points.size(), "the written file reads back to another row count");
  for (size_t i = 0; i < back.size(); ++i)
    fuzz::Check(back[i].pair == points[i].pair && back[i].track == points[i].track && back[i].world == points[i].world &&
                    back[i].kind == points[i].kind,
                "the written file reads back to other rows");
  return 0;
}
