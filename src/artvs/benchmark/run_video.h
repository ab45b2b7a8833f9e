#pragma once
// The video of one simulated run (issue 43, `artvs sim --index I --video run.mp4`): one frame per servo iteration,
// desired view | current view with the matches (drawMatchOverlay's picture) | the error curve so far, with the run's
// title, the iteration and the phase written on it.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "artvs/simulation/trial.h"

namespace artvs {

// A frame for camera images of size `image`: three panels of the image's aspect, 360 px high, sides even as codecs
// want them (1440 x 360 for the simulation camera's 1440 x 1080).
cv::Size runVideoFrameSize(cv::Size image);

// The frame of iteration `view` (BGR, runVideoFrameSize of the view's image); `history` holds the trace rows so far,
// this iteration's last, for the curves.
cv::Mat runVideoFrame(const IterationView& view, const std::vector<IterationTrace>& history, const std::string& title);

// A video file that takes one frame per iteration (an IterationObserver's calls).
class RunVideoWriter {
 public:
  // `path`: .mp4, written as MPEG-4 part 2 (fourcc 'mp4v') through OpenCV's FFmpeg backend, its folder made; Error
  // for another extension or when OpenCV cannot open the writer (an OpenCV without FFmpeg, an unwritable path).
  RunVideoWriter(const std::string& path, cv::Size image, const std::string& title, double fps = 15.0);
  void add(const IterationView& view);
  int frames() const { return static_cast<int>(history_.size()); }
  cv::Size frameSize() const { return size_; }

 private:
  std::string title_;
  cv::Size image_, size_;
  cv::VideoWriter writer_;
  std::vector<IterationTrace> history_;
};

}  // namespace artvs
