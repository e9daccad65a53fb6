// TIFF files through libtiff directly: the format the tools, the benchmark and the lab use,
// read and written without loading OpenCV's imgcodecs (which pulls in ~140 shared libraries,
// most of a one-shot tool's start-up). image_io.cpp is the only caller: it checks the sizes and
// falls back to OpenCV's decoder for the TIFF flavours read_tiff leaves to it.
#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <string>

namespace erfinv_stage {

// True when the file starts with a TIFF (or BigTIFF) signature; false when it does not, or
// cannot be opened (the caller's decoder then names that).
bool has_tiff_signature(const std::string& path);

// Reads the first page as cv::imread(IMREAD_UNCHANGED) would: 1 or 3 channels (BGR), 8/16-bit
// unsigned or 32/64-bit float, for strip-organised, contiguous, top-left MINISBLACK or RGB
// files with any compression libtiff decodes but JPEG. `check_size(width, height)` runs before
// anything is allocated and throws to refuse. Returns an empty Mat for any other flavour
// (palette, tiles, planar, YCbCr, signed, bi-level, ...: the caller's decoder reads those).
// Throws std::runtime_error "'<path>': <what>" for a damaged or truncated file.
cv::Mat read_tiff(const std::string& path,
                  const std::function<void(int width, int height)>& check_size);

// Writes an 8/16-bit unsigned or 32/64-bit float image of 1 or 3 channels (BGR) as an
// uncompressed TIFF (MINISBLACK or RGB), as cv::imwrite with COMPRESSION_NONE does.
// Throws std::runtime_error "'<path>': <what>" when the file cannot be written.
void write_tiff(const std::string& path, const cv::Mat& image);

}  // namespace erfinv_stage
