// TIFF through libtiff (core/tiff_file, behind read_image / write_image): what it reads and
// writes must equal what OpenCV's TIFF codec reads and writes, the TIFF flavours it leaves go to
// OpenCV's decoder, and a damaged file gives an error naming the file.
#include "tiff_file.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "erfinv_stage/core/image_io.hpp"

using namespace erfinv_stage;

namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "erfinv_tiff_file_" + name;
}

cv::Mat random_image(int rows, int cols, int type) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(11);
  const int depth = CV_MAT_DEPTH(type);
  const double hi = depth == CV_8U ? 256 : depth == CV_16U ? 65536 : 1.0;
  rng.fill(m, cv::RNG::UNIFORM, 0.0, hi);
  return m;
}

void no_size_check(int, int) {}

void expect_identical(const cv::Mat& a, const cv::Mat& b, const std::string& what) {
  ASSERT_EQ(a.type(), b.type()) << what;
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << what;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::vector<char> file_bytes(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void put_bytes(const std::string& p, const std::vector<char>& b) {
  std::ofstream(p, std::ios::binary).write(b.data(), std::streamsize(b.size()));
}

// Sets the value of a SHORT or LONG tag of a little-endian classic TIFF's first directory.
void patch_tag(std::vector<char>& b, uint16_t tag, uint32_t value) {
  auto u16 = [&](std::size_t o) { return uint16_t(uint8_t(b[o]) | uint8_t(b[o + 1]) << 8); };
  auto u32 = [&](std::size_t o) { return uint32_t(u16(o)) | uint32_t(u16(o + 2)) << 16; };
  ASSERT_EQ(b[0], 'I');
  const std::size_t ifd = u32(4);
  for (std::size_t e = 0; e < u16(ifd); ++e) {
    const std::size_t entry = ifd + 2 + 12 * e;
    if (u16(entry) != tag) continue;
    const uint32_t v = u16(entry + 2) == 3 /* SHORT */ ? std::min<uint32_t>(value, 65535) : value;
    for (int i = 0; i < 4; ++i) b[entry + 8 + i] = char((v >> (8 * i)) & 0xff);
    return;
  }
  FAIL() << "tag " << tag << " not found";
}

}  // namespace

// Files OpenCV wrote (its default LZW for integers, none for 1-channel float) read as OpenCV
// reads them. (Its default for 3-channel float is lossy LogLuv: OtherFlavoursFallBackToOpenCv.)
TEST(TiffFile, ReadsWhatOpenCvWroteAsOpenCvReadsIt) {
  for (const int type : {CV_8UC1, CV_16UC1, CV_32FC1, CV_64FC1, CV_8UC3, CV_16UC3, CV_32FC3}) {
    for (const int compression : {-1, 1 /* none */}) {
      if (type == CV_32FC3 && compression == -1) continue;
      const cv::Mat img = random_image(37, 53, type);
      const std::string p = temp_path("ocv.tif");
      std::vector<int> params;
      if (compression > 0) params = {cv::IMWRITE_TIFF_COMPRESSION, compression};
      ASSERT_TRUE(cv::imwrite(p, img, params));
      const std::string what = "type " + std::to_string(type) + " compression " +
                               std::to_string(compression);
      const cv::Mat ours = read_tiff(p, no_size_check);
      ASSERT_FALSE(ours.empty()) << what << ": left to OpenCV";
      expect_identical(ours, cv::imread(p, cv::IMREAD_UNCHANGED), what);
      expect_identical(ours, img, what);
      std::remove(p.c_str());
    }
  }
}

// What write_tiff writes, OpenCV reads back unchanged (and so do PIL and tifffile: the
// deblur_vs_skimage check reads the tool's TIFFs in Python).
TEST(TiffFile, WritesWhatOpenCvReadsBackExactly) {
  for (const int type : {CV_8UC1, CV_16UC1, CV_32FC1, CV_64FC1, CV_8UC3, CV_16UC3, CV_32FC3}) {
    const cv::Mat img = random_image(300, 211, type);  // several strips
    const std::string p = temp_path("ours.tiff");
    write_tiff(p, img);
    expect_identical(cv::imread(p, cv::IMREAD_UNCHANGED), img, "type " + std::to_string(type));
    expect_identical(read_tiff(p, no_size_check), img, "type " + std::to_string(type));
    std::remove(p.c_str());
  }
  // A view (not continuous) is written as its pixels.
  const cv::Mat big = random_image(40, 50, CV_32FC1);
  const cv::Mat roi = big(cv::Rect(3, 4, 20, 30));
  const std::string p = temp_path("roi.tif");
  write_tiff(p, roi);
  expect_identical(read_tiff(p, no_size_check), roi, "roi");
  std::remove(p.c_str());
}

// read_image / write_image route TIFF through libtiff, giving what the OpenCV route gave.
TEST(TiffFile, ImageIoScalesLibtiffReadsAsBefore) {
  const cv::Mat u16 = random_image(9, 14, CV_16UC1);
  const std::string p = temp_path("u16.tif");
  ASSERT_TRUE(cv::imwrite(p, u16));
  cv::Mat expected;
  u16.convertTo(expected, CV_32F, 1.0 / 65535);
  expect_identical(read_image(p), expected, "16-bit");
  const cv::Mat u8 = random_image(9, 14, CV_8UC1);
  ASSERT_TRUE(cv::imwrite(p, u8));
  u8.convertTo(expected, CV_32F, 1.0 / 255);
  expect_identical(read_image(p), expected, "8-bit");
  std::remove(p.c_str());
}

// The flavours read_tiff leaves (here RGBA and LogLuv) still read, through OpenCV.
TEST(TiffFile, OtherFlavoursFallBackToOpenCv) {
  const cv::Mat rgba = random_image(6, 7, CV_8UC4);
  const std::string p = temp_path("rgba.tif");
  ASSERT_TRUE(cv::imwrite(p, rgba));
  EXPECT_TRUE(read_tiff(p, no_size_check).empty());
  cv::Mat expected;
  cv::cvtColor(rgba, expected, cv::COLOR_BGRA2BGR);
  expected.convertTo(expected, CV_32F, 1.0 / 255);
  expect_identical(read_image(p), expected, "RGBA");
  const cv::Mat logluv = random_image(6, 7, CV_32FC3);
  ASSERT_TRUE(cv::imwrite(p, logluv));  // OpenCV 4.6's default for 3-channel float
  EXPECT_TRUE(read_tiff(p, no_size_check).empty());
  expect_identical(read_image(p), cv::imread(p, cv::IMREAD_UNCHANGED), "LogLuv");
  std::remove(p.c_str());
  // The content decides, not the name: a PNG named .tif, and a TIFF named .png.
  const cv::Mat u8 = random_image(5, 6, CV_8UC1);
  const std::string png = temp_path("png.png"), named_tif = temp_path("png_named.tif");
  ASSERT_TRUE(cv::imwrite(png, u8));
  std::filesystem::rename(png, named_tif);
  u8.convertTo(expected, CV_32F, 1.0 / 255);
  expect_identical(read_image(named_tif), expected, "PNG named .tif");
  const std::string tif = temp_path("t.tif"), named_png = temp_path("tif_named.png");
  write_tiff(tif, u8);
  std::filesystem::rename(tif, named_png);
  EXPECT_TRUE(has_tiff_signature(named_png));
  expect_identical(read_image(named_png), expected, "TIFF named .png");
  std::remove(named_tif.c_str());
  std::remove(named_png.c_str());
}

TEST(TiffFile, DamagedFilesGiveAnErrorNamingTheFile) {
  const std::string p = temp_path("damaged.tif");
  // Truncated pixel data: one strip (80 x 60 floats) that runs past the end of the file
  // (libtiff reads it as 3 strips of 25 rows: it chops large uncompressed strips).
  write_tiff(p, random_image(60, 80, CV_32FC1));
  std::vector<char> b = file_bytes(p);
  patch_tag(b, 273 /* StripOffsets */, uint32_t(b.size() - 80 * 60 * 4 / 2));
  put_bytes(p, b);
  std::string e = error_of([&] { read_image(p); });
  EXPECT_NE(e.find("'" + p + "': truncated or damaged TIFF: strip 1 of 3"), std::string::npos) << e;
  // Damaged LZW data (OpenCV's default compression for integers).
  ASSERT_TRUE(cv::imwrite(p, random_image(60, 80, CV_16UC1)));
  b = file_bytes(p);
  for (std::size_t i = 8; i < 4000 && i < b.size(); ++i) b[i] = char(0xff ^ (i * 37));
  put_bytes(p, b);
  e = error_of([&] { read_image(p); });
  EXPECT_NE(e.find("'" + p + "': "), std::string::npos) << e;
  EXPECT_NE(e.find("TIFF"), std::string::npos) << e;
  // A signature and nothing else.
  put_bytes(p, {'I', 'I', 42, 0, 8, 0, 0, 0});
  e = error_of([&] { read_image(p); });
  EXPECT_NE(e.find("'" + p + "': cannot read TIFF"), std::string::npos) << e;
  // A header claiming 65535 x 65535 pixels is refused before any allocation, naming the cap.
  write_tiff(p, random_image(4, 4, CV_32FC1));
  b = file_bytes(p);
  patch_tag(b, 256 /* ImageWidth */, 65535);
  patch_tag(b, 257 /* ImageLength */, 65535);
  put_bytes(p, b);
  e = error_of([&] { read_image(p); });
  EXPECT_NE(e.find("image of 65535 x 65535 pixels is too large"), std::string::npos) << e;
  e = error_of([&] { read_kernel(p); });
  EXPECT_NE(e.find("PSF TIFF of 65535 x 65535 pixels is too large"), std::string::npos) << e;
  std::remove(p.c_str());
  // An unwritable path.
  e = error_of([&] { write_image("/nonexistent-dir/x.tif", cv::Mat::zeros(2, 2, CV_32F)); });
  EXPECT_NE(e.find("'/nonexistent-dir/x.tif': cannot write image"), std::string::npos) << e;
}
