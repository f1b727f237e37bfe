#include "jpeg_round_trip.hpp"

#include <turbojpeg.h>

#include <stdexcept>
#include <string>

#include "vine/demand.hpp"

namespace vine::sim {

JpegRoundTrip::JpegRoundTrip(int width, int height, int quality)
    : width_(width), height_(height), quality_(quality), compressor_(tjInitCompress()), decompressor_(tjInitDecompress()) {
  VINE_DEMAND(width > 0 && height > 0 && quality >= 1 && quality <= 100);
  if (compressor_ == nullptr || decompressor_ == nullptr) {
    if (compressor_ != nullptr) tjDestroy(compressor_);
    if (decompressor_ != nullptr) tjDestroy(decompressor_);
    throw std::runtime_error("TurboJPEG: cannot create a codec: " + std::string(tjGetErrorStr2(nullptr)));
  }
  jpeg_.resize(tjBufSize(width, height, TJSAMP_422));
}

JpegRoundTrip::~JpegRoundTrip() {
  tjDestroy(compressor_);
  tjDestroy(decompressor_);
}

std::size_t JpegRoundTrip::apply(std::vector<std::uint8_t>& bgr) {
  VINE_DEMAND(bgr.size() == static_cast<std::size_t>(width_) * height_ * 3);
  unsigned char* jpeg = jpeg_.data();
  unsigned long size = jpeg_.size();
  if (tjCompress2(compressor_, bgr.data(), width_, 0, height_, TJPF_BGR, &jpeg, &size, TJSAMP_422, quality_,
                  TJFLAG_NOREALLOC) != 0) {
    throw std::runtime_error("TurboJPEG: encoding failed: " + std::string(tjGetErrorStr2(compressor_)));
  }
  if (tjDecompress2(decompressor_, jpeg, size, bgr.data(), width_, 0, height_, TJPF_BGR, 0) != 0) {
    throw std::runtime_error("TurboJPEG: decoding failed: " + std::string(tjGetErrorStr2(decompressor_)));
  }
  return size;
}

}  // namespace vine::sim
