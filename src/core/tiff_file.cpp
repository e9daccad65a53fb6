#include "tiff_file.hpp"

#include <tiffio.h>

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "erfinv_stage/core/resource_limits.hpp"

namespace erfinv_stage {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("'" + path + "': " + what);
}

// libtiff's messages go to this handle's string, not to stderr (the first error is the cause).
int keep_first_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  auto& error = *static_cast<std::string*>(user);
  if (!error.empty()) return 1;
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  error = (module && *module ? std::string(module) + ": " : std::string()) + buf;
  return 1;
}
int ignore_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

TiffHandle open_tiff(const std::string& path, const char* mode, std::string& error) {
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(opts, keep_first_error, &error);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, ignore_warning, nullptr);
  // No single libtiff buffer beyond the largest image the caps allow (4 samples of 8 bytes).
  TIFFOpenOptionsSetMaxSingleMemAlloc(opts, tmsize_t(limits::kImagePixels) * 4 * 8);
  TiffHandle t(TIFFOpenExt(path.c_str(), mode, opts));
  TIFFOpenOptionsFree(opts);
  return t;
}

// The OpenCV depth of a (bits, sample format) pair the fast path decodes; -1 for any other.
int cv_depth(uint16_t bits, uint16_t format) {
  if (format == SAMPLEFORMAT_UINT && bits == 8) return CV_8U;
  if (format == SAMPLEFORMAT_UINT && bits == 16) return CV_16U;
  if (format == SAMPLEFORMAT_IEEEFP && bits == 32) return CV_32F;
  if (format == SAMPLEFORMAT_IEEEFP && bits == 64) return CV_64F;
  return -1;
}

// BGR <-> RGB for any depth (cvtColor takes no 64-bit float).
cv::Mat swap_red_blue(const cv::Mat& m) {
  cv::Mat out(m.size(), m.type());
  const int from_to[] = {0, 2, 1, 1, 2, 0};
  cv::mixChannels(&m, 1, &out, 1, from_to, 3);
  return out;
}

}  // namespace

bool has_tiff_signature(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char b[4] = {0, 0, 0, 0};
  if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
  const bool intel = b[0] == 'I' && b[1] == 'I' && (b[2] == 42 || b[2] == 43) && b[3] == 0;
  const bool motorola = b[0] == 'M' && b[1] == 'M' && b[2] == 0 && (b[3] == 42 || b[3] == 43);
  return intel || motorola;
}

cv::Mat read_tiff(const std::string& path,
                  const std::function<void(int width, int height)>& check_size) {
  std::string error;
  const TiffHandle t = open_tiff(path, "r", error);
  if (!t) fail(path, "cannot read TIFF: " + (error.empty() ? "libtiff could not open it" : error));

  uint32_t width = 0, height = 0;
  uint16_t photometric = 0, samples = 1, bits = 1, format = SAMPLEFORMAT_UINT,
           planar = PLANARCONFIG_CONTIG, orientation = ORIENTATION_TOPLEFT,
           compression = COMPRESSION_NONE;
  if (!TIFFGetField(t.get(), TIFFTAG_IMAGEWIDTH, &width) ||
      !TIFFGetField(t.get(), TIFFTAG_IMAGELENGTH, &height))
    fail(path, "TIFF has no image width or length");
  if (!TIFFGetField(t.get(), TIFFTAG_PHOTOMETRIC, &photometric)) return {};
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_SAMPLESPERPIXEL, &samples);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_ORIENTATION, &orientation);
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_COMPRESSION, &compression);

  const int depth = cv_depth(bits, format);
  const bool gray = photometric == PHOTOMETRIC_MINISBLACK && samples == 1;
  const bool rgb = photometric == PHOTOMETRIC_RGB && samples == 3;
  if (depth < 0 || !(gray || rgb) || planar != PLANARCONFIG_CONTIG || TIFFIsTiled(t.get()) ||
      orientation != ORIENTATION_TOPLEFT || compression == COMPRESSION_JPEG ||
      compression == COMPRESSION_OJPEG || !TIFFIsCODECConfigured(compression))
    return {};  // a flavour OpenCV's decoder reads (or names as unsupported)

  if (width == 0 || height == 0) fail(path, "TIFF is empty (0 pixels)");
  check_size(width > uint32_t(limits::kImageSide) ? limits::kImageSide + 1 : int(width),
             height > uint32_t(limits::kImageSide) ? limits::kImageSide + 1 : int(height));

  cv::Mat image(int(height), int(width), CV_MAKETYPE(depth, samples));
  const std::size_t row_bytes = std::size_t(width) * image.elemSize();
  if (TIFFScanlineSize64(t.get()) != uint64_t(row_bytes))
    fail(path, "TIFF row size " + std::to_string(TIFFScanlineSize64(t.get())) + " bytes does not match " +
                   std::to_string(width) + " pixels of " + std::to_string(image.elemSize()) + " bytes");
  uint32_t rows_per_strip = height;
  TIFFGetFieldDefaulted(t.get(), TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
  rows_per_strip = std::min(std::max(rows_per_strip, 1u), height);
  const uint32_t strips = TIFFNumberOfStrips(t.get());
  if (uint64_t(strips) * rows_per_strip < height)
    fail(path, "TIFF has " + std::to_string(strips) + " strips of " + std::to_string(rows_per_strip) +
                   " rows for " + std::to_string(height) + " rows");
  uchar* data = image.data;  // continuous: strip s holds rows [s * rows_per_strip, ...)
  for (uint32_t s = 0, row = 0; row < height; ++s, row += rows_per_strip) {
    const uint32_t rows = std::min(rows_per_strip, height - row);
    const tmsize_t want = tmsize_t(rows) * tmsize_t(row_bytes);
    const tmsize_t got = TIFFReadEncodedStrip(t.get(), s, data + std::size_t(row) * row_bytes, want);
    if (got != want)
      fail(path, "truncated or damaged TIFF: strip " + std::to_string(s) + " of " +
                     std::to_string(strips) + " " +
                     (error.empty() ? "holds " + std::to_string(got < 0 ? 0 : got) + " of " +
                                          std::to_string(want) + " bytes"
                                    : "cannot be decoded (" + error + ")"));
  }
  return rgb ? swap_red_blue(image) : image;
}

void write_tiff(const std::string& path, const cv::Mat& image) {
  const int depth = image.depth();
  const int channels = image.channels();
  if ((depth != CV_8U && depth != CV_16U && depth != CV_32F && depth != CV_64F) ||
      (channels != 1 && channels != 3) || image.empty())
    fail(path, "cannot write a TIFF of type " + std::to_string(image.type()) +
                   " (1 or 3 channels of 8/16-bit unsigned or 32/64-bit float)");
  const cv::Mat file_order = channels == 3 ? swap_red_blue(image)
                             : image.isContinuous() ? image : image.clone();
  std::string error;
  const TiffHandle t = open_tiff(path, "w", error);
  if (!t) fail(path, "cannot write image: " + (error.empty() ? "cannot create the file" : error));
  const bool is_float = depth == CV_32F || depth == CV_64F;
  const std::size_t row_bytes = std::size_t(image.cols) * image.elemSize();
  // Strips of about 256 KiB: few libtiff calls, and any reader's strip buffer stays small.
  const uint32_t rows_per_strip =
      uint32_t(std::max<std::size_t>(1, std::min<std::size_t>(image.rows, (256 << 10) / row_bytes)));
  const bool tagged =
      TIFFSetField(t.get(), TIFFTAG_IMAGEWIDTH, uint32_t(image.cols)) &&
      TIFFSetField(t.get(), TIFFTAG_IMAGELENGTH, uint32_t(image.rows)) &&
      TIFFSetField(t.get(), TIFFTAG_BITSPERSAMPLE, uint16_t(image.elemSize1() * 8)) &&
      TIFFSetField(t.get(), TIFFTAG_SAMPLESPERPIXEL, uint16_t(channels)) &&
      TIFFSetField(t.get(), TIFFTAG_SAMPLEFORMAT,
                   uint16_t(is_float ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT)) &&
      TIFFSetField(t.get(), TIFFTAG_PHOTOMETRIC,
                   uint16_t(channels == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK)) &&
      TIFFSetField(t.get(), TIFFTAG_PLANARCONFIG, uint16_t(PLANARCONFIG_CONTIG)) &&
      TIFFSetField(t.get(), TIFFTAG_COMPRESSION, uint16_t(COMPRESSION_NONE)) &&
      TIFFSetField(t.get(), TIFFTAG_ROWSPERSTRIP, rows_per_strip);
  if (!tagged) fail(path, "cannot write image: " + error);
  for (uint32_t s = 0, row = 0; row < uint32_t(image.rows); ++s, row += rows_per_strip) {
    const uint32_t rows = std::min(rows_per_strip, uint32_t(image.rows) - row);
    const tmsize_t size = tmsize_t(rows) * tmsize_t(row_bytes);
    if (TIFFWriteEncodedStrip(t.get(), s, file_order.data + std::size_t(row) * row_bytes, size) != size)
      fail(path, "cannot write image: " + (error.empty() ? "write error (disk full?)" : error));
  }
  if (!TIFFFlush(t.get()))
    fail(path, "cannot write image: " + (error.empty() ? "write error (disk full?)" : error));
}

}  // namespace erfinv_stage
