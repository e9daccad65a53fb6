#include "erfinv_stage/ros/design_params.hpp"

#include <stdexcept>

#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/design/scene_statistics.hpp"
#include "erfinv_stage/experiment/experiment_images.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

DesignSettings load_design_settings(const ros::NodeHandle& nh) {
  DesignSettings s;
  RestorationModel& m = s.model;
  m.sigma = params::get_in_range(nh, "design_sigma", m.sigma, 0.0, 1.0);
  m.lambda = params::get_non_negative(nh, "design_lambda", m.lambda);
  m.iterations = params::get_int_in_range(nh, "design_iterations", m.iterations, 1, 10000);
  m.boundary = parse_rl_boundary(
      params::get_one_of(nh, "design_boundary", "symmetric", {"symmetric", "zero", "periodic", "taper"}));
  m.predictor =
      parse_error_predictor(params::get_one_of(nh, "design_predictor", "rl", {"rl", "wiener"}));
  const std::string scene = params::get_string(nh, "design_scene", "prior");
  if (scene != "prior") {
    std::vector<cv::Mat> images;
    try {
      for (const auto& im : load_latent_images(collect_image_paths({scene})))
        images.push_back(im.image);
    } catch (const std::runtime_error& e) {
      throw InvalidArgument(nh.resolveName("design_scene"), "'" + scene + "'", e.what());
    }
    m.scene = fit_scene_statistics(images);
    m.frame = images.front().size();
  }
  const int w = params::get_int_in_range(nh, "design_frame_width", 0, 0, 1 << 16);
  const int h = params::get_int_in_range(nh, "design_frame_height", 0, 0, 1 << 16);
  if (w > 0) m.frame.width = w;
  if (h > 0) m.frame.height = h;
  s.entry_speeds = params::get_positive_list(nh, "design_entry_speeds", {});
  s.t_final_max = params::get_non_negative(nh, "design_t_final_max", 0.0);
  try {
    validate(m);
  } catch (const InvalidArgument& e) {
    std::string key = "design_" + e.parameter();
    for (char& c : key) c = c == ' ' ? '_' : c;
    throw InvalidArgument(nh.resolveName(key), e.value(), e.bound());
  }
  return s;
}

}  // namespace erfinv_stage
