// The plugin core loads on demand for every image format but plain TIFF (opencv_codecs.hpp):
// OpenCV's imread and imwrite, unchanged.
#include <opencv2/imgcodecs.hpp>

#include "opencv_codecs.hpp"

namespace {

cv::Mat imread_unchanged(const std::string& path) { return cv::imread(path, cv::IMREAD_UNCHANGED); }

bool imwrite(const std::string& path, const cv::Mat& image, const std::vector<int>& params) {
  return cv::imwrite(path, image, params);
}

const erfinv_stage::opencv_codecs::Api kApi{&imread_unchanged, &imwrite};

}  // namespace

extern "C" __attribute__((visibility("default"))) const erfinv_stage::opencv_codecs::Api*
erfinv_stage_opencv_codecs_api() {
  return &kApi;
}
