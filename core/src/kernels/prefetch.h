// Prefetch helpers for the disk method's passes over an image (disk/): private
// to the core.
#pragma once

#include <cstddef>

#include <opencv2/core.hpp>

namespace limbus::kernels {

// Asks for the pixels of line n's spans of `region` ahead of a pass over them
// (nothing for a line outside it). A span is a few cache lines and the next
// line's lies a frame row further (7.4 KB on a 3712-column 16-bit image): too
// short a stream for the hardware prefetcher, and the passes over the band
// waited on memory.
template <typename Region>  // disk/segmentation.h's PixelRegion
inline void PrefetchSpans(const cv::Mat& image, const Region& region, int n) {
  if (n < 0 || n >= region.height() || n >= image.rows) return;
  const unsigned char* row = image.ptr(n);
  const int elem = static_cast<int>(image.elemSize()), step = 64 / elem;
  for (int k = 0; k < region.SpanCount(n); ++k) {
    const auto& sp = region.SpanAt(n, k);
    if (sp.end <= sp.begin) continue;
    for (int m = sp.begin; m < sp.end; m += step) __builtin_prefetch(row + m * elem);
    __builtin_prefetch(row + (sp.end - 1) * elem);
  }
}

// The same for one pixel, (m, n); nothing outside the frame.
inline void PrefetchPixel(const cv::Mat& image, int m, int n) {
  if (m >= 0 && n >= 0 && m < image.cols && n < image.rows)
    __builtin_prefetch(image.ptr(n) + static_cast<std::size_t>(m) * image.elemSize());
}

}  // namespace limbus::kernels
