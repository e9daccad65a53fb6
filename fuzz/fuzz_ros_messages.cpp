// ROS message deserialisation plus conversion, for every message type the nodelets take: the
// first byte picks the type, the rest is deserialised the way our own code turns bytes into a
// message (deserialize_bounded: the length prefixes checked against the bytes left, then
// ros::serialization), then the message goes through the ros-layer conversion (conversions.hpp,
// cv_bridge) and the component check the nodelet calls. Refusals must be InvalidArgument or
// std::runtime_error; anything else aborts. roscpp's own deserialiser for live topics resizes
// to a length prefix unchecked (27 GB for one bogus JointState, the first finding here): that
// hole is roscpp's, documented in the README's Security section, and not fuzzed here.
//   StageTrajectory  stage_driver/commanded, executed (motion estimator, mock camera),
//                    ExecuteTrajectory goal (stage driver: CaptureJob::make)
//   PlanCapture req  planner ~plan: from_msg(limits), to_request, plan_capture
//   Capture goal     coordinator: to_request(spec)
//   MoveTo req       stage driver ~move_to: PositioningJob::make
//   PSF              coordinator, deblur: from_msg (checked, normalised)
//   ExposureEvent    mock camera, motion estimator: times to seconds
//   Image            coordinator, deblur, motion estimator: cv_bridge
//   JointState       coordinator
#include <cv_bridge/cv_bridge.h>
#include <ros/serialization.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/image_encodings.h>

#include "erfinv_stage/ros/conversions.hpp"
#include "erfinv_stage/ros/message_layout.hpp"
#include "erfinv_stage/timing/capture_job.hpp"
#include "erfinv_stage/timing/positioning_job.hpp"
#include "fuzz_input.hpp"

using namespace erfinv_stage;

namespace {

// deserialize_bounded throws InvalidArgument for a length prefix the bytes cannot hold, and
// ros::serialization throws StreamOverrunException on short data: a dropped message, as roscpp
// drops one whose deserialiser throws (message_deserializer.cpp).
template <class M>
bool decode(const std::uint8_t* data, std::size_t size, M& msg) {
  try {
    deserialize_bounded(data, size, msg);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

StageSetup mock_setup() {  // config/stage.yaml + config/mock_stage.yaml
  StageSetup s;
  s.limits.travel_min = 0;
  s.limits.travel_max = 120;
  s.limits.v_max = 250;
  s.limits.a_max = 20000;
  s.positioning_speed = 40;
  s.positioning_accel = 1000;
  return s;
}

template <class M>
void seed(const std::string& name, std::uint8_t kind, const M& msg) {
  std::vector<std::uint8_t> b(ros::serialization::serializationLength(msg));
  ros::serialization::OStream s(b.data(), static_cast<std::uint32_t>(b.size()));
  ros::serialization::serialize(s, msg);
  fuzz::write_seed(name, kind, b);
}

}  // namespace

// Seeds: one valid message of each type (a planned capture as the planner sends it).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (!fuzz::seed_dir()) return 0;
  CaptureRequest r;
  r.profile.entry_speed = 50;  // Table I (erfinv needs one above 2 gamma / tau = 12 mm/s)
  r.limits = mock_setup().limits;
  const CapturePlan plan = plan_capture(r);
  seed("trajectory", 0, to_msg(plan, 0.01, "seed"));
  PlanCapture::Request plan_req;
  plan_req.spec = to_msg(r);
  plan_req.px_per_mm = 20;
  plan_req.sample_dt = 0.01;
  seed("plan_request", 1, plan_req);
  CaptureGoal goal;
  goal.spec = plan_req.spec;
  goal.iterations = 30;
  seed("capture_goal", 2, goal);
  MoveTo::Request move;
  move.position = 10;
  seed("move_to", 3, move);
  seed("psf", 4, to_msg(psf_from_profile(*plan.profile, 20)));
  ExposureEvent ev;
  ev.trajectory_id = "seed";
  ev.start = ros::Time(10, 0), ev.end = ros::Time(10, 500000000), ev.mid = ros::Time(10, 250000000);
  seed("exposure", 5, ev);
  cv::Mat img(4, 6, CV_8UC1, cv::Scalar(7));
  seed("image", 6, *cv_bridge::CvImage(std_msgs::Header(), "mono8", img).toImageMsg());
  sensor_msgs::JointState js;
  js.name = {"carriage"};
  js.position = {1.5};
  seed("joint_state", 7, js);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t kind = data[0] % 8;
  ++data;
  --size;
  static const StageSetup setup = mock_setup();
  static const CarriagePosition carriage(setup.drive.grid(0.0));
  switch (kind) {
    case 0: {
      StageTrajectory m;
      if (!decode(data, size, m)) break;
      fuzz::expect_refusal_only([&] { to_request(m); });
      fuzz::expect_refusal_only([&] {
        const std::vector<TrajectoryState> samples = samples_from_msg(m);
        check_trajectory_samples(samples, setup.limits);
        CaptureJob::make(m.trajectory_id, samples, plan_from_msg(m), setup, carriage);
      });
      break;
    }
    case 1: {
      PlanCapture::Request m;
      if (!decode(data, size, m)) break;
      fuzz::expect_refusal_only([&] {
        const StageLimits limits = m.override_limits ? from_msg(m.limits) : setup.limits;
        const CapturePlan plan = plan_capture(to_request(m.spec, limits));
        if (m.sample_dt > 0) to_msg(plan, m.sample_dt, "fuzz");
        if (m.px_per_mm > 0) psf_from_profile(*plan.profile, m.px_per_mm, m.angle_deg);
      });
      break;
    }
    case 2: {
      CaptureGoal m;
      if (!decode(data, size, m)) break;
      fuzz::expect_refusal_only([&] { plan_capture(to_request(m.spec, setup.limits)); });
      break;
    }
    case 3: {
      MoveTo::Request m;
      if (!decode(data, size, m)) break;
      fuzz::expect_refusal_only([&] { PositioningJob::make(m.position, m.speed, setup, carriage); });
      break;
    }
    case 4: {
      PSF m;
      if (!decode(data, size, m)) break;
      fuzz::expect_refusal_only([&] {
        from_msg(m);
        psf_source_from_msg(m.source);
      });
      break;
    }
    case 5: {
      ExposureEvent m;
      if (!decode(data, size, m)) break;
      volatile double sum = m.start.toSec() + m.end.toSec() + m.mid.toSec() + m.header.stamp.toSec();
      (void)sum;
      break;
    }
    case 6: {
      sensor_msgs::Image m;
      if (!decode(data, size, m)) break;
      fuzz::expect_refusal_only([&] {
        try {
          cv_bridge::toCvCopy(m);
        } catch (const cv_bridge::Exception& e) {  // a refusal (bad encoding or size)
        }
      });
      break;
    }
    default: {
      sensor_msgs::JointState m;
      decode(data, size, m);
      break;
    }
  }
  return 0;
}
