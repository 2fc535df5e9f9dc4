// What the image commands share (cmd_frontend.cc: matches and vo --kitti; cmd_image_stats.cc; cmd_render.cc).
#pragma once

#include <cstdint>
#include <vector>

#include "tools/commands.h"
#include "tools/frontend/kitti_dataset.h"
#include "tools/frontend/stereo_frontend.h"
#include "tools/progress.h"

namespace noisevo::cli {

// The front-end options' one check (FrontendOptions::Check), as an InputError naming the option.
void CheckFrontend(const frontend::FrontendOptions& o);
// Frames [first, last] of a sequence (last < 0: to the end); InputError naming --first or --last.
void Range(const frontend::KittiSequence& s, int first, int last, int* a, int* b);

// Feature tracks over frames. A track links a feature's temporal matches: a match whose frame k-1 feature was
// the frame-k feature of a match of the pair before continues that match's track; any other match starts a
// new one (ids 0, 1, ... in order of birth). Link takes one pair's MatchTemporal feature indices (frame k and
// k-1) and returns its matches' tracks, keeping frame k's for the next pair.
struct TrackLinker {
  std::vector<std::int64_t> prev_track;  // the track of each frame k-1 feature (-1: none yet)
  std::int64_t next_track = 0;
  std::vector<std::int64_t> Link(const std::vector<int>& index, const std::vector<int>& prev_index,
                                 size_t curr_features) {
    std::vector<std::int64_t> tracks(index.size()), curr_track(curr_features, -1);
    for (size_t j = 0; j < index.size(); ++j) {
      const std::int64_t t = prev_track[prev_index[j]];
      tracks[j] = t >= 0 ? t : next_track++;
      curr_track[index[j]] = tracks[j];
    }
    prev_track = std::move(curr_track);
    return tracks;
  }
};

// Runs the front end over the frame range: pair k (k = 1 .. b - a) in `on_pair(k, matches, octaves, tracks)`
// (the A-KAZE octave of each match's frame-k left feature, and its feature track).
template <typename F>
void ForEachPair(const frontend::KittiSequence& s, int a, int b, const frontend::FrontendOptions& o,
                 F on_pair) {
  frontend::StereoFrame prev = frontend::DetectStereo(frontend::ReadGrayImage(s.left[a]), frontend::ReadGrayImage(s.right[a]), o);
  TrackLinker linker{std::vector<std::int64_t>(prev.features.size(), -1)};
  Progress progress("front end", b - a);
  for (int k = a + 1; k <= b; ++k) {
    frontend::StereoFrame curr =
        frontend::DetectStereo(frontend::ReadGrayImage(s.left[k]), frontend::ReadGrayImage(s.right[k]), o);
    std::vector<int> index, prev_index;
    const std::vector<StereoMatch> matches = frontend::MatchTemporal(prev, curr, o, &index, &prev_index);
    std::vector<int> octaves;
    for (int i : index) octaves.push_back(curr.features[i].octave);
    const std::vector<std::int64_t> tracks = linker.Link(index, prev_index, curr.features.size());
    on_pair(k - a, matches, octaves, tracks);
    prev = std::move(curr);
    progress.Update(k - a);
  }
  progress.Finish();
}

}  // namespace noisevo::cli
