// The latent scene under the camera: a grey image on [0, 1], at the camera's own pixel scale
// (one scene pixel = one image pixel at the working distance), from a file or generated.
// Where the scene sits in the world (which carriage position sees its centre) belongs to the
// renderer (exposure_renderer.hpp).
#pragma once

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace erfinv_stage {

// Debian's visp-images-data Solvay photograph, 2126 x 1463: larger than the lab's 1936 x 1216
// sensor plus an exposure's motion at 8 px/mm.
std::string default_scene_path();

// Reads an image file as grey on [0, 1] (image_io's read_image) and resizes it by `scale`
// (INTER_AREA when shrinking, INTER_CUBIC when enlarging; 1 = as is). Throws std::runtime_error
// when the file cannot be read, InvalidArgument on a bad scale or an empty result.
cv::Mat load_scene(const std::string& path, double scale = 1.0);

// Generated scenes, deterministic in `seed`:
//   "texture"      multi-scale smoothed noise (structure at every scale: good for tracking and
//                  for telling PSFs apart),
//   "checkerboard" 16 px squares, 0.2 / 0.8,
//   "bars"         vertical bars of growing frequency (a resolution chart along the motion).
std::vector<std::string> generated_scene_names();
cv::Mat generate_scene(const std::string& kind, cv::Size size, std::uint64_t seed = 1);

// Throws InvalidArgument unless the scene is non-empty CV_32FC1 with every pixel in [0, 1].
void validate_scene(const cv::Mat& scene);

}  // namespace erfinv_stage
