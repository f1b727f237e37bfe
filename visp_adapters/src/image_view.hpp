#pragma once
// A ViSP grey image seen by OpenCV without a copy (the trackers' shared view of a frame).
#include <visp3/core/vpImage.h>

#include <opencv2/core.hpp>

namespace vine::visp {

/// vpImage<unsigned char> as a cv::Mat header (no copy).
inline cv::Mat asMat(const vpImage<unsigned char>& image) {
  return cv::Mat(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()), CV_8UC1,
                 const_cast<unsigned char*>(image.bitmap));
}

}  // namespace vine::visp
