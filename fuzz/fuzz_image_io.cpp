// Image and kernel loading (core/image_io): the bytes become a file (PNG, TIFF, PGM, JPEG or a
// CSV / TIFF kernel, chosen by the first byte) that read_image / read_kernel load; then what
// a tool does next: validate_psf on the kernel. Failures must be std::runtime_error (the file
// and what is wrong) or InvalidArgument; the pixel and tap caps hold before allocation.
#include <unistd.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "fuzz_input.hpp"

using namespace erfinv_stage;

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (!fuzz::seed_dir()) return 0;
  cv::Mat gray(6, 8, CV_8UC1), colour(5, 4, CV_16UC3), kernel = cv::Mat::zeros(1, 5, CV_32F);
  cv::randu(gray, 0, 255);
  cv::randu(colour, 0, 65535);
  kernel.at<float>(0, 1) = 0.25f, kernel.at<float>(0, 2) = 0.5f, kernel.at<float>(0, 3) = 0.25f;
  std::vector<std::uint8_t> b;
  cv::imencode(".png", gray, b), fuzz::write_seed("gray.png", 0, b);
  cv::imencode(".png", colour, b), fuzz::write_seed("colour16.png", 0, b);
  cv::imencode(".tiff", colour, b), fuzz::write_seed("colour.tiff", 1, b);
  cv::imencode(".pgm", gray, b), fuzz::write_seed("gray.pgm", 2, b);
  cv::imencode(".jpg", gray, b), fuzz::write_seed("gray.jpg", 3, b);
  const std::string csv = "# kernel\n0,0.25,0.5,0.25,0\n";
  fuzz::write_seed("kernel.csv", 4, std::vector<std::uint8_t>(csv.begin(), csv.end()));
  cv::imencode(".tiff", kernel, b), fuzz::write_seed("kernel.tif", 5, b);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kinds[] = {".png", ".tiff", ".pgm", ".jpg", ".csv", ".tif"};
  const int kind = data[0] % 6;
  const bool kernel = kind >= 4;
  static const std::string base = "/tmp/erfinv_fuzz_image_io_" + std::to_string(getpid());
  const std::string path = base + kinds[kind];
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  fuzz::expect_refusal_only([&] {
    if (kernel) {
      const cv::Mat k = read_kernel(path);
      validate_psf(k, 1e-3);
    } else {
      read_image(path, (data[0] & 0x80) ? ImageColour::Gray : ImageColour::Keep);
    }
  });
  unlink(path.c_str());
  return 0;
}
