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

// Feature tracks over frames, the one track linker (vo --kitti, matches, temporal-stats). A track links a
// feature's temporal matches: a match whose frame k-1 feature was the frame-k feature of a match of the pair
// before continues that match's track; any other match starts a new one (ids 0, 1, ... in order of birth).
// Link takes one pair's matched feature indices (frame k and k-1) and returns its matches' tracks, keeping frame
// k's for the next pair. It also keeps every feature's length (frames seen, 1 for an unmatched one): the lengths
// of the tracks born after the first frame and ended before the last, neither cut by the sequence, are the
// feature-track statistic the simulator's tracks.mean_length takes (docs/simulator.md; checked against
// tests/reference/opencv_tracks.py).
struct TrackLinker {
  explicit TrackLinker(size_t first_features)
      : prev_track(first_features, -1), prev_born(first_features, 0), prev_length(first_features, 1) {}
  std::vector<std::int64_t> prev_track;  // the track of each frame k-1 feature (-1: none yet)
  std::vector<int> prev_born, prev_length;  // each frame k-1 feature's first frame and frames seen
  std::int64_t next_track = 0;
  int frame = 0;                   // the last frame linked
  std::vector<int> ended_lengths;  // frames seen, of each feature's track born after frame 0 and ended since
  std::vector<std::int64_t> Link(const std::vector<int>& index, const std::vector<int>& prev_index,
                                 size_t curr_features) {
    ++frame;
    std::vector<std::int64_t> tracks(index.size()), curr_track(curr_features, -1);
    std::vector<int> curr_born(curr_features, frame), curr_length(curr_features, 1);
    std::vector<char> continued(prev_track.size(), 0);
    for (size_t j = 0; j < index.size(); ++j) {
      const int p = prev_index[j], c = index[j];
      const std::int64_t t = prev_track[p];
      tracks[j] = t >= 0 ? t : next_track++;
      curr_track[c] = tracks[j];
      curr_born[c] = prev_born[p];
      curr_length[c] = prev_length[p] + 1;
      continued[p] = 1;
    }
    for (size_t p = 0; p < prev_track.size(); ++p)
      if (!continued[p] && prev_born[p] > 0) ended_lengths.push_back(prev_length[p]);
    prev_track = std::move(curr_track);
    prev_born = std::move(curr_born);
    prev_length = std::move(curr_length);
    return tracks;
  }
};

// Runs the front end over the frame range: pair k (k = 1 .. b - a) in `on_pair(k, matches, octaves, tracks)`
// (the A-KAZE octave of each match's frame-k left feature, and its feature track).
template <typename F>
void ForEachPair(const frontend::KittiSequence& s, int a, int b, const frontend::FrontendOptions& o,
                 F on_pair) {
  frontend::StereoFrame prev = frontend::DetectStereo(frontend::ReadGrayImage(s.left[a]), frontend::ReadGrayImage(s.right[a]), o);
  TrackLinker linker(prev.features.size());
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
