#include "erfinv_stage/core/image_io.hpp"

#include <opencv2/imgproc.hpp>

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <mutex>
#include <vector>

#include "erfinv_stage/core/resource_limits.hpp"
#include "opencv_codecs.hpp"
#include "tiff_file.hpp"

namespace erfinv_stage {
namespace {

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("'" + path + "': " + what);
}

std::string depth_name(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "depth " + std::to_string(depth);
  }
}

// The image caps go to OpenCV's decoders, which check a file's header before they allocate
// (they read these variables once, at the first decode; a value the user set is kept).
void cap_decoders() {
  static std::once_flag once;
  std::call_once(once, [] {
    setenv("CV_IO_MAX_IMAGE_PIXELS", std::to_string(limits::kImagePixels).c_str(), 0);
    setenv("CV_IO_MAX_IMAGE_WIDTH", std::to_string(limits::kImageSide).c_str(), 0);
    setenv("CV_IO_MAX_IMAGE_HEIGHT", std::to_string(limits::kImageSide).c_str(), 0);
  });
}

const std::string kImageCap = "images are capped at " + number(double(limits::kImagePixels)) +
                              " pixels and " + std::to_string(limits::kImageSide) + " per side";

void check_image_size(const std::string& path, const std::string& what, int cols, int rows) {
  if (std::size_t(cols) * std::size_t(rows) > limits::kImagePixels || cols > limits::kImageSide ||
      rows > limits::kImageSide)
    fail(path, what + " of " + std::to_string(cols) + " x " + std::to_string(rows) +
                   " pixels is too large: " + kImageCap);
}

// The file as cv::imread(IMREAD_UNCHANGED) gives it, failing with a message naming the file;
// `what` is "image" or "PSF TIFF". TIFF goes through libtiff (tiff_file), the rest (and the TIFF
// flavours it leaves) through OpenCV's decoders, loaded only then (opencv_codecs).
cv::Mat checked_imread(const std::string& path, const std::string& what) {
  if (has_tiff_signature(path)) {
    cv::Mat tiff = read_tiff(path, [&](int cols, int rows) { check_image_size(path, what, cols, rows); });
    if (!tiff.empty()) return tiff;
  }
  cap_decoders();
  cv::Mat raw;
  try {
    raw = opencv_codecs::api().imread_unchanged(path);
  } catch (const cv::Exception& e) {
    fail(path, "cannot read " + what + ": " + e.what() + " (" + kImageCap + ")");
  } catch (const std::runtime_error& e) {
    fail(path, "cannot read " + what + ": " + e.what());
  }
  if (raw.empty())
    fail(path, "cannot read " + what + " (missing file, unsupported format, or " + kImageCap + ")");
  check_image_size(path, what, raw.cols, raw.rows);
  return raw;
}

// TIFF through libtiff, uncompressed: lossless (float TIFFs round-trip exactly; OpenCV 4.6's
// default for multi-channel float TIFF is lossy SGILOG) and what PIL and tifffile write: LZW
// barely shrinks float noise and costs time to encode. The rest through OpenCV's encoders.
void checked_imwrite(const std::string& path, const cv::Mat& image) {
  if (is_tiff_path(path)) {
    write_tiff(path, image);
    return;
  }
  bool ok = false;
  try {
    ok = opencv_codecs::api().imwrite(path, image, {});
  } catch (const cv::Exception& e) {
    fail(path, std::string("cannot write image: ") + e.what());
  } catch (const std::runtime_error& e) {
    fail(path, std::string("cannot write image: ") + e.what());
  }
  if (!ok) fail(path, "cannot write image (unknown extension or unwritable path)");
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

}  // namespace

bool is_tiff_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".tif" || ext == ".tiff";
}

double full_scale(int depth) {
  switch (depth) {
    case CV_8U: return 255.0;
    case CV_16U: return 65535.0;
    case CV_32F:
    case CV_64F: return 1.0;
    default: return 0.0;
  }
}

cv::Mat read_image(const std::string& path, ImageColour colour) {
  const cv::Mat raw = checked_imread(path, "image");

  const double dn = full_scale(raw.depth());
  if (dn == 0)
    fail(path, "unsupported pixel type " + depth_name(raw.depth()) +
                   " (expected 8/16-bit unsigned or float)");

  cv::Mat img;
  if (raw.depth() == CV_32F)
    img = raw;  // unscaled: no copy (a 9 MB copy is ~2300 first-touch page faults)
  else
    raw.convertTo(img, CV_32F, 1.0 / dn);
  switch (img.channels()) {
    case 1: break;
    case 3: break;
    case 4: cv::cvtColor(img, img, cv::COLOR_BGRA2BGR); break;
    default:
      fail(path, "unsupported channel count " + std::to_string(img.channels()) +
                     " (expected 1, 3 or 4)");
  }
  if (colour == ImageColour::Gray && img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  return img;
}

void write_image(const std::string& path, const cv::Mat& image, int png_bits) {
  if (image.empty()) fail(path, "cannot write an empty image");
  if (image.depth() != CV_32F && image.depth() != CV_64F)
    fail(path, "write_image expects a float image, got " + depth_name(image.depth()));
  if (image.channels() != 1 && image.channels() != 3)
    fail(path, "write_image expects 1 or 3 channels, got " + std::to_string(image.channels()));

  const std::string ext = lower_extension(path);
  cv::Mat out;
  if (is_tiff_path(path)) {
    if (image.depth() == CV_32F)
      out = image;  // unscaled: the exact values round-trip, and no copy
    else
      image.convertTo(out, CV_32F);
  } else if (ext == ".png" && png_bits == 16) {
    image.convertTo(out, CV_16U, full_scale(CV_16U));  // saturate_cast clips to [0, 65535]
  } else if (ext == ".png" && png_bits != 8) {
    fail(path, "png_bits = " + std::to_string(png_bits) + " is invalid: must be 8 or 16");
  } else if (ext.empty()) {
    fail(path, "no file extension: cannot choose an image format");
  } else {
    image.convertTo(out, CV_8U, full_scale(CV_8U));
  }
  checked_imwrite(path, out);
}

cv::Mat read_kernel(const std::string& path) {
  cv::Mat kernel;
  if (is_tiff_path(path)) {
    const cv::Mat raw = checked_imread(path, "PSF TIFF");
    if (raw.channels() != 1)
      fail(path, "PSF TIFF has " + std::to_string(raw.channels()) + " channels, expected 1");
    if (raw.depth() != CV_32F && raw.depth() != CV_64F)
      fail(path, "PSF TIFF is " + depth_name(raw.depth()) + ", expected 32-bit float");
    if (raw.total() > limits::kPsfTaps)
      fail(path, "PSF TIFF has " + std::to_string(raw.total()) + " taps; PSFs are capped at " +
                     number(double(limits::kPsfTaps)));
    raw.convertTo(kernel, CV_32F);
    return kernel;
  }

  std::ifstream in(path);
  if (!in) fail(path, "cannot open PSF file");
  std::vector<std::vector<float>> rows;
  std::string line;
  int line_no = 0;
  std::size_t taps = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<float> row;
    std::stringstream fields(t);
    std::string field;
    int col = 0;
    while (std::getline(fields, field, ',')) {
      ++col;
      const std::string f = trim(field);
      double v = 0;
      // from_chars: locale-independent, and it must consume the whole field.
      const char* first = f.data();
      const char* last = f.data() + f.size();
      if (!f.empty() && *first == '+') ++first;
      const auto res = std::from_chars(first, last, v);
      if (f.empty() || res.ec != std::errc() || res.ptr != last)
        fail(path, "line " + std::to_string(line_no) + ", column " + std::to_string(col) +
                       ": '" + f + "' is not a number");
      if (++taps > limits::kPsfTaps)
        fail(path, "line " + std::to_string(line_no) + ": more than " +
                       number(double(limits::kPsfTaps)) + " values; PSFs are capped at that many taps");
      row.push_back(static_cast<float>(v));
    }
    if (!t.empty() && t.back() == ',')
      fail(path, "line " + std::to_string(line_no) + " ends with a comma (empty value)");
    if (!rows.empty() && row.size() != rows.front().size())
      fail(path, "line " + std::to_string(line_no) + " has " + std::to_string(row.size()) +
                     " values, the first row has " + std::to_string(rows.front().size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) fail(path, "PSF file holds no kernel values");
  kernel.create(static_cast<int>(rows.size()), static_cast<int>(rows.front().size()), CV_32F);
  for (int r = 0; r < kernel.rows; ++r)
    std::copy(rows[r].begin(), rows[r].end(), kernel.ptr<float>(r));
  return kernel;
}

void write_kernel(const std::string& path, const cv::Mat& kernel) {
  if (kernel.empty()) fail(path, "cannot write an empty PSF kernel");
  if (kernel.channels() != 1 || (kernel.depth() != CV_32F && kernel.depth() != CV_64F))
    fail(path, "PSF kernel must be 1-channel float, got " + depth_name(kernel.depth()) + " with " +
                   std::to_string(kernel.channels()) + " channels");
  cv::Mat k;
  kernel.convertTo(k, CV_32F);
  if (is_tiff_path(path)) {
    checked_imwrite(path, k);
    return;
  }
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os.precision(9);  // 9 significant digits reproduce every float exactly
  for (int r = 0; r < k.rows; ++r) {
    const float* p = k.ptr<float>(r);
    for (int c = 0; c < k.cols; ++c) os << (c ? "," : "") << static_cast<double>(p[c]);
    os << '\n';
  }
  std::ofstream out(path);
  if (!out) fail(path, "cannot open PSF file for writing");
  out << os.str();
  out.flush();
  if (!out) fail(path, "error while writing PSF file");
}

}  // namespace erfinv_stage
