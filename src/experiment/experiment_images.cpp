#include "erfinv_stage/experiment/experiment_images.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/imaging/scene.hpp"

namespace erfinv_stage {
namespace fs = std::filesystem;
namespace {

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* e : {".png", ".jpg", ".jpeg", ".pgm", ".ppm", ".pnm", ".pbm", ".bmp",
                        ".tif", ".tiff", ".webp"})
    if (ext == e) return true;
  return false;
}

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

}  // namespace

std::vector<std::string> collect_image_paths(const std::vector<std::string>& inputs) {
  if (inputs.empty()) throw std::runtime_error("no images given (files or directories)");
  std::vector<std::string> paths;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(in))
        if (e.is_regular_file() && is_image_file(e.path())) found.push_back(e.path().string());
      if (found.empty())
        throw std::runtime_error("image directory '" + in + "' holds no image files");
      std::sort(found.begin(), found.end());
      paths.insert(paths.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in, ec)) {
      paths.push_back(in);
    } else {
      throw std::runtime_error("image path '" + in + "' does not exist");
    }
  }
  return paths;
}

cv::Size parse_size(const std::string& option, const std::string& text) {
  const auto x = text.find_first_of("xX");
  auto positive_int = [&](const std::string& s) {
    if (s.empty() || s.size() > 6 || !std::all_of(s.begin(), s.end(), ::isdigit) || std::stoi(s) <= 0)
      throw std::invalid_argument(option + ": '" + text +
                                  "' is not a size WxH of positive integers (e.g. 256x256)");
    return std::stoi(s);
  };
  if (x == std::string::npos) positive_int("");
  return cv::Size(positive_int(text.substr(0, x)), positive_int(text.substr(x + 1)));
}

LatentImage load_latent_image(const std::string& path, cv::Size crop, cv::Size resize) {
  cv::Mat img = read_image(path, ImageColour::Gray);
  if (!crop.empty()) {
    if (crop.width > img.cols || crop.height > img.rows)
      throw std::runtime_error("image '" + path + "' is " + size_text(img.size()) +
                               ", smaller than the crop " + size_text(crop));
    img = img(cv::Rect((img.cols - crop.width) / 2, (img.rows - crop.height) / 2, crop.width,
                       crop.height))
              .clone();
  }
  if (!resize.empty() && resize != img.size()) {
    cv::Mat out;
    cv::resize(img, out, resize, 0, 0, cv::INTER_AREA);
    img = out;
  }
  validate_scene(img);
  return {path, img};
}

std::vector<LatentImage> load_latent_images(const std::vector<std::string>& paths, cv::Size crop,
                                            cv::Size resize) {
  std::vector<LatentImage> images;
  images.reserve(paths.size());
  for (const auto& p : paths) images.push_back(load_latent_image(p, crop, resize));
  return images;
}

}  // namespace erfinv_stage
