// The latent images of the simulation experiment: files or directories, used exactly as
// given (grey when colour, scaled to [0,1] by image_io), cropped or resized only on request.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace erfinv_stage {

struct LatentImage {
  std::string name;  // the file path
  cv::Mat image;     // CV_32FC1 on [0, 1]
};

// Expands directories (their image files, not recursive, sorted by name) and keeps files in
// the given order. Throws std::runtime_error naming a path that does not exist, a directory
// without image files, or an empty input list.
std::vector<std::string> collect_image_paths(const std::vector<std::string>& inputs);

// "256x256" -> 256 x 256 (width x height). Throws std::invalid_argument naming `option`.
cv::Size parse_size(const std::string& option, const std::string& text);

// Reads one image. `crop` (non-empty): the centred crop of that size, an error when the image
// is smaller. Then `resize` (non-empty): resampled to that size (INTER_AREA). Throws
// std::runtime_error naming the file on read errors, InvalidArgument on values outside [0,1].
LatentImage load_latent_image(const std::string& path, cv::Size crop = cv::Size(),
                              cv::Size resize = cv::Size());

std::vector<LatentImage> load_latent_images(const std::vector<std::string>& paths,
                                            cv::Size crop = cv::Size(),
                                            cv::Size resize = cv::Size());

}  // namespace erfinv_stage
