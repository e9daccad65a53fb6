// Image and PSF-kernel files for the tools. TIFF (what the tools, benchmarks and labs use) is
// read and written with libtiff; every other format, and the TIFF flavours libtiff's path leaves
// (palette, tiled, planar, alpha, ...), with OpenCV's imgcodecs, loaded only when such a file is
// met: a tool on TIFF starts without it. The file's content decides how it is read, its
// extension how it is written.
// Images are float32 in [0,1] in memory: 8-bit files are divided by 255, 16-bit by 65535,
// 32-bit float TIFF is taken unscaled so that it round-trips exactly.
// Every failure throws std::runtime_error naming the file and what is wrong.
#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace erfinv_stage {

enum class ImageColour {
  Keep,  // 1 channel stays 1, colour becomes 3 channels (BGR, OpenCV's order)
  Gray   // colour is converted to one luminance channel
};

// Digital numbers at full scale (intensity 1) of an OpenCV depth: the one mapping between stored
// pixels (files, ROS images, camera frames) and the core's [0, 1]. 255 for 8-bit, 65535 for
// 16-bit unsigned, 1 for float (taken as it is); 0 for any other depth (not taken).
double full_scale(int depth);

// Reads `path` into CV_32FC1 or CV_32FC3. An alpha channel is dropped.
cv::Mat read_image(const std::string& path, ImageColour colour = ImageColour::Keep);

// Writes a CV_32F (1 or 3 channel) image. The format follows the extension:
// .tif/.tiff -> 32-bit float TIFF, unscaled and uncompressed (exact); .png -> 16-bit PNG, clipped to [0,1];
// any other extension OpenCV can write (.jpg, .bmp, .pgm, ...) -> 8-bit, clipped to [0,1].
// `png_bits` selects 8 or 16 bits for .png.
void write_image(const std::string& path, const cv::Mat& image, int png_bits = 16);

// True when the name ends in .tif or .tiff (case-insensitive).
bool is_tiff_path(const std::string& path);

// A PSF kernel file: CSV (one kernel row per line, comma separated; blank lines and lines
// starting with '#' are skipped) or a 1-channel 32-bit float TIFF for .tif/.tiff names.
// Returns CV_32FC1. The kernel is not validated or normalised here (see validate_psf).
cv::Mat read_kernel(const std::string& path);
// Writes CV_32FC1 (or CV_64FC1) as CSV with 9 significant digits (float round trip) or as a
// float TIFF for .tif/.tiff names.
void write_kernel(const std::string& path, const cv::Mat& kernel);

}  // namespace erfinv_stage
