// The points file of a points scene (scene.points_file; noisevo twin writes it): one row a row of a simulated
// pair, docs/file-formats.md#points.
//
//   pair,track,x,y,z,kind
//   1,17,-3.2081,1.1020,14.5203,inlier
//
// pair >= 1; track an integer >= -1 (-1: a row of its pair alone); x, y, z the point in the trajectory's world
// frame (m); kind inlier, uniform, near_miss or wrong_disparity. Every row of one track gives the same point,
// and a track has one row a pair.
#pragma once

#include <string>
#include <vector>

#include "sim/scenario.h"

namespace noisevo::io {

// io::InputError naming the file and line for a missing column, a field of the wrong type, a repeated track in
// one pair or a track whose rows disagree on its point.
std::vector<sim::ScenePoint> ReadScenePoints(const std::string& path);
// The file's text (each coordinate the shortest text that reads back to the same double: the reader gives back
// exactly these rows).
std::string FormatScenePoints(const std::vector<sim::ScenePoint>& points);

}  // namespace noisevo::io
