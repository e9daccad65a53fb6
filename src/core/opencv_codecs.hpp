// OpenCV's imgcodecs (PNG, JPEG, PGM, BMP, ... and the TIFF flavours tiff_file leaves to it),
// loaded on demand from a plugin beside the core library (src/core/codecs/). imgcodecs pulls in
// ~140 shared libraries (GDAL among them): linked into core they were most of a one-shot tool's
// start-up even when it reads and writes only TIFF. image_io.cpp is the only caller.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace erfinv_stage {
namespace opencv_codecs {

// What the plugin exports: cv::imread and cv::imwrite, nothing else (the checks stay in
// image_io.cpp). Both may throw cv::Exception.
struct Api {
  cv::Mat (*imread_unchanged)(const std::string& path);
  bool (*imwrite)(const std::string& path, const cv::Mat& image, const std::vector<int>& params);
};

// The plugin's entry point, `extern "C"` so that dlsym finds it by this name.
constexpr const char* kEntryPoint = "erfinv_stage_opencv_codecs_api";

// Loads the plugin at the first call (thread-safe) and returns its functions. Throws
// std::runtime_error naming the plugin file and the loader's error when it cannot be loaded.
const Api& api();

}  // namespace opencv_codecs
}  // namespace erfinv_stage
