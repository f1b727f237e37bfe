#pragma once
// A camera's MJPG compression: an 8-bit BGR frame encoded as JPEG and decoded again, in
// place, by libjpeg-turbo's TurboJPEG (a kept library: its DCT, quantisation tables and
// chroma subsampling are the ones real encoders use). Private to vine::sim's renderer.
//
// The JPEG buffer is sized once for the worst case (tjBufSize) and never reallocated
// (TJFLAG_NOREALLOC); libjpeg's own working memory is malloc'ed and freed inside each
// encode and decode, as libjpeg does for every image.
#include <cstdint>
#include <vector>

namespace vine::sim {

class JpegRoundTrip {
 public:
  /// quality in 1..100 (libjpeg's scale), 4:2:2 chroma subsampling.
  JpegRoundTrip(int width, int height, int quality);
  ~JpegRoundTrip();
  JpegRoundTrip(const JpegRoundTrip&) = delete;
  JpegRoundTrip& operator=(const JpegRoundTrip&) = delete;

  /// Replaces `bgr` (width * height * 3 bytes) by its decoded JPEG; returns the JPEG's size
  /// in bytes. Throws std::runtime_error with TurboJPEG's message on failure.
  std::size_t apply(std::vector<std::uint8_t>& bgr);

 private:
  int width_, height_, quality_;
  void* compressor_;    // tjhandle
  void* decompressor_;  // tjhandle
  std::vector<unsigned char> jpeg_;
};

}  // namespace vine::sim
