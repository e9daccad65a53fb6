// erfinv_track: image-plane translation of frames against a reference, with ViSP (the offline
// entry to motion estimation for frames recorded as files or exported from a rosbag).
//
//   erfinv_track --reference REF.png FRAME... [--method template|klt] [--cost ssd|zncc] [--json]
//
// Frames are tracked in the order given, as one sequence (each predicted from the previous one,
// the template renewed with chained offsets before it leaves the image).
// dx_px, dy_px: displacement of the image CONTENT, a scene point at (u, v) in REF is at
// (u + dx, v + dy) in the frame. A frame that cannot be tracked (or read) has ok=false, null
// displacements and a reason. --json prints
//   {"frames":[{"file":..,"dx_px":..,"dy_px":..,"ok":true|false[,"score":..][,"reason":..]},...]}
// Exit status: 0 when every frame was tracked, 3 when some were not, 1 on an error (unreadable
// or textureless reference), 2 for a bad command line.
#include <boost/program_options.hpp>

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/core/image_io.hpp"
#include "erfinv_stage/motion/translation_tracker.hpp"
#include "tool_main.hpp"

namespace po = boost::program_options;
using namespace erfinv_stage;
using tool::json_string;

namespace {

struct Result {
  std::string file;
  FrameTranslation t;
};

int run(const std::string& reference, const std::vector<std::string>& files,
        const TrackerOptions& options, bool json) {
  auto tracker = make_translation_tracker(options);
  tracker->reset(read_image(reference, ImageColour::Gray));
  std::vector<Result> results;
  int failed = 0;
  for (const std::string& f : files) {
    Result r{f, {}};
    try {
      r.t = tracker->track(read_image(f, ImageColour::Gray));
    } catch (const std::exception& e) {
      r.t.ok = false;
      r.t.reason = e.what();
    }
    failed += r.t.ok ? 0 : 1;
    results.push_back(r);
  }
  std::ostringstream os;
  os.precision(6);
  os << std::fixed;
  if (json) {
    os << "{\"frames\":[";
    for (size_t i = 0; i < results.size(); ++i) {
      const Result& r = results[i];
      os << (i ? "," : "") << "{\"file\":" << json_string(r.file);
      if (r.t.ok) os << ",\"dx_px\":" << r.t.dx << ",\"dy_px\":" << r.t.dy << ",\"ok\":true";
      else os << ",\"dx_px\":null,\"dy_px\":null,\"ok\":false";
      os << ",\"score\":" << r.t.score;
      if (!r.t.ok) os << ",\"reason\":" << json_string(r.t.reason);
      os << "}";
    }
    os << "],\"method\":" << json_string(to_string(options.method))
       << ",\"reinitialisations\":" << tracker->reinitialisations() << "}\n";
  } else {
    for (const Result& r : results) {
      if (r.t.ok)
        os << r.file << ": dx " << r.t.dx << " px, dy " << r.t.dy << " px (score " << r.t.score
           << ")\n";
      else
        os << r.file << ": not tracked: " << r.t.reason << "\n";
    }
  }
  std::cout << os.str();
  return failed ? 3 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string reference, method = "template", cost = "ssd";
  std::vector<std::string> frames;
  bool json = false;
  TrackerOptions o;
  po::options_description d("erfinv_track options");
  d.add_options()
      ("help,h", "show this help")
      ("reference", po::value(&reference)->required(), "reference frame (any image file)")
      ("frame", po::value(&frames)->multitoken(), "frames to track, in sequence order")
      ("method", po::value(&method)->default_value(method), "template (ViSP) or klt")
      ("cost", po::value(&cost)->default_value(cost), "template cost: ssd or zncc")
      ("template-width", po::value(&o.template_width)->default_value(o.template_width),
       "template zone width, px (at most 60% of the image)")
      ("template-height", po::value(&o.template_height)->default_value(o.template_height),
       "template zone height, px")
      ("pyramid-levels", po::value(&o.pyramid_levels)->default_value(o.pyramid_levels),
       "template pyramid levels (1 = none)")
      ("min-zncc", po::value(&o.min_zncc)->default_value(o.min_zncc),
       "a frame matching the template worse than this is not tracked")
      ("json", po::bool_switch(&json), "print one JSON object");
  po::positional_options_description pos;
  pos.add("frame", -1);
  return tool::main("erfinv_track", [&] {
    po::variables_map vm;
    const bool go_on = tool::as_usage([&] {
      const std::string usage =
          "erfinv_track --reference REF.png FRAME... [--method template|klt] [--json]";
      if (!tool::parse(argc, argv, d, vm, pos, usage)) return false;
      if (frames.empty()) throw tool::UsageError("give at least one FRAME");
      o.method = tracking_method_from_string(method);
      if (cost == "ssd") o.cost = TemplateCost::Ssd;
      else if (cost == "zncc") o.cost = TemplateCost::Zncc;
      else throw tool::UsageError("--cost '" + cost + "' is unknown: use ssd or zncc");
      return true;
    });
    return go_on ? run(reference, frames, o, json) : 0;
  });
}
