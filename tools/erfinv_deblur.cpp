// erfinv_deblur: Richardson-Lucy restoration of an image file with a PSF file.
//
//   erfinv_deblur --input blurred.tif --psf psf.csv --iterations 30 --output restored.tif
//       [--boundary zero|symmetric|periodic|taper] [--init 0.5|observed] [--damping D]
//       [--accelerate] [--threads T] [--reference latent.tif] [--json]
//
// Images: 8/16-bit files are scaled to [0,1]; 32-bit float TIFF is read and written unscaled.
// PSF: CSV (one kernel row per line) or 32-bit float TIFF. With --boundary zero --init 0.5 and
// no damping/acceleration the result equals scikit-image's richardson_lucy(clip=False).
// Errors: one line on stderr, exit status 1 (2 for a bad command line).
#include <boost/program_options.hpp>

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/core/huge_page_allocator.hpp"
#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/experiment/image_quality.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"
#include "tool_main.hpp"

namespace po = boost::program_options;
using namespace erfinv_stage;

namespace {

struct Args {
  std::string input, psf, output, reference, weights, boundary = "zero", init = "0.5",
      row_convolution = "auto";
  bool json = false, gray = false;
  RlOptions rl;
};

RlInit parse_init(const std::string& s, double& value) {
  if (s == "observed") return RlInit::Observed;
  std::string v = s.rfind("constant:", 0) == 0 ? s.substr(9) : s;
  std::size_t used = 0;
  try {
    value = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != v.size())
    throw std::invalid_argument("--init '" + s + "' is invalid: must be observed, a number or "
                                "constant:<number>");
  return RlInit::Constant;
}

// MSE over all pixels and channels.
double mse(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.channels() != b.channels())
    throw std::invalid_argument("--reference has size " + std::to_string(b.cols) + "x" +
                                std::to_string(b.rows) + "x" + std::to_string(b.channels()) +
                                ", the restored image " + std::to_string(a.cols) + "x" +
                                std::to_string(a.rows) + "x" + std::to_string(a.channels()));
  const double ss = cv::norm(a, b, cv::NORM_L2SQR);
  return ss / static_cast<double>(a.total() * a.channels());
}

int run(const Args& a) {
  const cv::Mat image = read_image(a.input, a.gray ? ImageColour::Gray : ImageColour::Keep);
  const cv::Mat psf = read_kernel(a.psf);
  cv::Mat weights;
  if (!a.weights.empty()) weights = read_image(a.weights, ImageColour::Gray);
  cv::Mat reference;
  if (!a.reference.empty())
    reference = read_image(a.reference, a.gray ? ImageColour::Gray : ImageColour::Keep);

  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();  // CPU time of all threads: what a loaded machine keeps
  const RlResult r = richardson_lucy(image, psf, a.rl, weights);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_seconds = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  for (const std::string& w : r.warnings) std::cerr << "warning: " << w << "\n";
  write_image(a.output, r.image);

  std::ostringstream os;
  os.precision(9);
  if (a.json) {
    os << "{\"seconds\":" << seconds << ",\"cpu_seconds\":" << cpu_seconds
       << ",\"iterations\":" << r.iterations;
    if (!reference.empty()) {
      const double m = mse(r.image, reference);
      os << ",\"mse\":" << m << ",\"psnr\":" << psnr_from_mse(m);
    }
    os << "}\n";
  } else {
    os << "restored " << a.input << " -> " << a.output << ": " << r.iterations
       << " iterations (" << r.engine << ", boundary " << to_string(a.rl.boundary) << ") in "
       << seconds << " s";
    if (r.acceleration_fallbacks) os << ", " << r.acceleration_fallbacks << " acceleration fallbacks";
    if (r.converged) os << ", stopped on relative change";
    if (!reference.empty()) {
      const double m = mse(r.image, reference);
      os << "; MSE " << m << ", PSNR " << psnr_from_mse(m) << " dB";
    }
    os << "\n";
  }
  std::cout << os.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  use_huge_pages_for_large_images();  // a one-shot process: first-touch faults cost ~30 %
  retain_freed_heap_memory();         // freed image buffers are reused, not re-faulted
  Args a;
  po::options_description d("erfinv_deblur options");
  d.add_options()
      ("help,h", "show this help")
      ("input", po::value(&a.input)->required(), "observed image (PNG/TIFF/...)")
      ("psf", po::value(&a.psf)->required(), "PSF kernel: CSV or 32-bit float TIFF")
      ("iterations", po::value(&a.rl.iterations)->required(), "Richardson-Lucy iterations")
      ("output", po::value(&a.output)->required(),
       "restored image: .tif/.tiff = float unscaled, .png = 16-bit, else 8-bit")
      ("boundary", po::value(&a.boundary)->default_value(a.boundary),
       "zero (scikit-image), symmetric, periodic or taper")
      ("init", po::value(&a.init)->default_value(a.init),
       "initial estimate: a constant (0.5 as scikit-image) or 'observed'")
      ("damping", po::value(&a.rl.damping)->default_value(0.0),
       "deconvlucy's DAMPAR (0 = off)")
      ("readout", po::value(&a.rl.readout)->default_value(0.0),
       "readout noise / background term (deconvlucy's READOUT)")
      ("weights", po::value(&a.weights), "per-pixel weight image (0 = ignore the pixel)")
      ("accelerate", po::bool_switch(&a.rl.accelerate), "Biggs-Andrews acceleration")
      ("stop", po::value(&a.rl.stop_relative_change)->default_value(0.0),
       "stop when the relative change of an iteration falls below this (0 = off)")
      ("allow-negative", "do not clamp the estimate at 0")
      ("gray", po::bool_switch(&a.gray), "convert colour input (and reference) to gray")
      ("threads", po::value(&a.rl.threads)->default_value(0), "threads (0 = all)")
      ("row-convolution", po::value(&a.row_convolution)->default_value(a.row_convolution),
       "1-D PSFs: auto (direct below 160 taps, FFT from there), direct or fft")
      ("reference", po::value(&a.reference), "latent image: report MSE and PSNR against it")
      ("json", po::bool_switch(&a.json),
       "print {\"seconds\":..,\"iterations\":..[,\"mse\":..,\"psnr\":..]}");
  return tool::main("erfinv_deblur", [&] {
    po::variables_map vm;
    if (!tool::parse(argc, argv, d, vm)) return 0;
    a.rl.non_negative = vm.count("allow-negative") == 0;
    a.rl.boundary = parse_rl_boundary(a.boundary);
    a.rl.init = parse_init(a.init, a.rl.init_value);
    if (a.row_convolution == "direct")
      a.rl.row_convolution = RlRowConvolution::Direct;
    else if (a.row_convolution == "fft")
      a.rl.row_convolution = RlRowConvolution::Fft;
    else if (a.row_convolution != "auto")
      throw tool::UsageError("--row-convolution '" + a.row_convolution +
                             "' must be auto, direct or fft");
    return run(a);
  });
}
