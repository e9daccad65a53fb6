// rostest of erfinv_stage/DeblurNodelet (test/deblur.test): the restored image against the core
// richardson_lucy (32FC1 and mono16 in, input encoding or 32FC1 out), PSFs that are refused
// (not summing to 1, size mismatch, larger than the image), unmatched stamps, the drop policy's
// warning and counters (never a silent loss), and dynamic_reconfigure of the iterations.
#include "erfinv_stage/ros/conversions.hpp"

#include <cv_bridge/cv_bridge.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <erfinv_stage/DeblurConfig.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "erfinv_stage/core/exposure_profile.hpp"
#include "erfinv_stage/core/profile_factory.hpp"
#include "erfinv_stage/core/psf.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"
#include "reconfigure_client.hpp"

namespace erfinv_stage {
namespace {

namespace enc = sensor_msgs::image_encodings;
constexpr double kWait = 10.0;  // s, on a loaded VM

// Everything received, under one lock.
struct Inbox {
  std::mutex m;
  std::vector<sensor_msgs::ImageConstPtr> restored, restored_drop;
  // The latest diagnostics of each instance, keyed by its "queue policy" value (queue | drop).
  std::map<std::string, std::map<std::string, std::string>> diag;
  std::map<std::string, std::vector<uint8_t>> diag_levels;  // every level seen
  std::vector<std::string> log;                              // /rosout warnings and errors
};

class DeblurTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    nh_ = new ros::NodeHandle;
    in_ = new Inbox;
    Inbox* in = in_;
    subs_.push_back(nh_->subscribe<sensor_msgs::Image>(
        "/deblur/image_restored", 20, [in](const sensor_msgs::ImageConstPtr& m) {
          std::lock_guard<std::mutex> l(in->m); in->restored.push_back(m); }));
    subs_.push_back(nh_->subscribe<sensor_msgs::Image>(
        "/deblur_drop/image_restored", 50, [in](const sensor_msgs::ImageConstPtr& m) {
          std::lock_guard<std::mutex> l(in->m); in->restored_drop.push_back(m); }));
    subs_.push_back(nh_->subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 50, [in](const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
          std::lock_guard<std::mutex> l(in->m);
          for (const auto& s : m->status) {
            if (s.hardware_id != "deblur") continue;
            std::map<std::string, std::string> kv;
            for (const auto& v : s.values) kv[v.key] = v.value;
            if (!kv.count("queue policy")) continue;
            in->diag[kv["queue policy"]] = kv;
            in->diag_levels[kv["queue policy"]].push_back(s.level);
          }
        }));
    subs_.push_back(nh_->subscribe<rosgraph_msgs::Log>(
        "/rosout", 200, [in](const rosgraph_msgs::LogConstPtr& m) {
          if (m->level < rosgraph_msgs::Log::WARN) return;
          std::lock_guard<std::mutex> l(in->m); in->log.push_back(m->msg); }));
    image_pub_ = new ros::Publisher(nh_->advertise<sensor_msgs::Image>("camera/image_raw", 20));
    psf_pub_ = new ros::Publisher(nh_->advertise<PSF>("psf", 20));
    drop_image_pub_ = new ros::Publisher(nh_->advertise<sensor_msgs::Image>("drop/image_raw", 50));
    drop_psf_pub_ = new ros::Publisher(nh_->advertise<PSF>("drop/psf", 50));
    // The nodelets are up and connected, and both have reported diagnostics once.
    ASSERT_TRUE(wait_until([] {
      return image_pub_->getNumSubscribers() > 0 && psf_pub_->getNumSubscribers() > 0 &&
             drop_image_pub_->getNumSubscribers() > 0 && drop_psf_pub_->getNumSubscribers() > 0;
    }, 30.0)) << "the deblur nodelets did not subscribe";
    ASSERT_TRUE(wait_for([](Inbox& i) { return i.diag.count("queue") && i.diag.count("drop"); }, 30.0))
        << "no diagnostics from the deblur nodelets";
  }

  static bool wait_until(const std::function<bool()>& pred, double seconds = kWait) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end) {
      if (pred()) return true;
      ros::WallDuration(0.02).sleep();
    }
    return pred();
  }
  static bool wait_for(const std::function<bool(Inbox&)>& pred, double seconds = kWait) {
    return wait_until([&] { std::lock_guard<std::mutex> l(in_->m); return pred(*in_); }, seconds);
  }

  static std::size_t counter(const std::string& policy, const std::string& key) {
    std::lock_guard<std::mutex> l(in_->m);
    return std::stoul(in_->diag.at(policy).at(key));
  }
  static bool logged(const std::string& text) {
    std::lock_guard<std::mutex> l(in_->m);
    for (const auto& s : in_->log)
      if (s.find(text) != std::string::npos) return true;
    return false;
  }

  // The PSF of an erfinv profile with a short window (+-1.5 mm: about 25 px at 8 px/mm).
  static Psf core_psf() {
    ProfileSpec spec;
    spec.gamma = 1.5;
    spec.entry_speed = 10.0;  // mm/s, > 2 gamma / tau
    return psf_from_profile(*make_profile(spec), 8.0);
  }

  // A 64 x 48 scene (bars, a disc, a ramp) blurred with `kernel`, in [0.05, 0.85].
  static cv::Mat blurred_scene(const cv::Mat& kernel) {
    cv::Mat latent(48, 64, CV_32F);
    for (int r = 0; r < latent.rows; ++r)
      for (int c = 0; c < latent.cols; ++c)
        latent.at<float>(r, c) = 0.05f + 0.3f * c / latent.cols + (((c / 6) % 2) ? 0.3f : 0.0f);
    cv::circle(latent, cv::Point(40, 24), 8, cv::Scalar(0.85), -1);
    cv::Mat blurred;
    cv::filter2D(latent, blurred, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
    return blurred;
  }

  // The nodelet's options as config/deblur.yaml sets them, with `iterations`.
  static RlOptions yaml_options(int iterations) {
    RlOptions o;
    o.iterations = iterations;
    o.boundary = RlBoundary::Symmetric;
    o.damping = 0.0;
    o.accelerate = false;
    o.init = RlInit::Constant;
    o.threads = 0;
    return o;
  }

  static sensor_msgs::ImagePtr image_msg(const cv::Mat& image, const std::string& encoding,
                                         const ros::Time& stamp) {
    cv_bridge::CvImage cv;
    cv.header.stamp = stamp;
    cv.header.frame_id = "camera";
    cv.encoding = encoding;
    cv.image = image;
    return cv.toImageMsg();
  }
  static PSF psf_msg(const Psf& psf, const ros::Time& stamp) {
    PSF m = to_msg(psf);
    m.header.stamp = stamp;
    m.header.frame_id = "camera";
    return m;
  }

  // A fresh stamp for every pair (the exact-time sync only looks forward).
  static ros::Time next_stamp() {
    static ros::Time t(1000, 0);
    t += ros::Duration(0.5);
    return t;
  }

  // The restored image on /deblur with `stamp`, or null after kWait.
  static sensor_msgs::ImageConstPtr restored(const ros::Time& stamp, bool drop_instance = false,
                                             double seconds = kWait) {
    sensor_msgs::ImageConstPtr found;
    wait_for([&](Inbox& i) {
      for (const auto& m : drop_instance ? i.restored_drop : i.restored)
        if (m->header.stamp == stamp) { found = m; return true; }
      return false;
    }, seconds);
    return found;
  }

  static double max_abs_diff(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat a64, b64;
    a.convertTo(a64, CV_64F);
    b.convertTo(b64, CV_64F);
    return cv::norm(a64, b64, cv::NORM_INF);
  }

  static ros::NodeHandle* nh_;
  static Inbox* in_;
  static std::vector<ros::Subscriber> subs_;
  static ros::Publisher *image_pub_, *psf_pub_, *drop_image_pub_, *drop_psf_pub_;
};

ros::NodeHandle* DeblurTest::nh_ = nullptr;
Inbox* DeblurTest::in_ = nullptr;
std::vector<ros::Subscriber> DeblurTest::subs_;
ros::Publisher *DeblurTest::image_pub_ = nullptr, *DeblurTest::psf_pub_ = nullptr,
               *DeblurTest::drop_image_pub_ = nullptr, *DeblurTest::drop_psf_pub_ = nullptr;

TEST_F(DeblurTest, Float32MatchesTheCore) {
  const Psf psf = core_psf();
  ASSERT_LT(psf.kernel.cols, 64);
  const cv::Mat observed = blurred_scene(psf.kernel);
  const ros::Time stamp = next_stamp();
  psf_pub_->publish(psf_msg(psf, stamp));
  image_pub_->publish(image_msg(observed, enc::TYPE_32FC1, stamp));
  const sensor_msgs::ImageConstPtr out = restored(stamp);
  ASSERT_TRUE(out) << "no restored image";
  EXPECT_EQ(out->header.frame_id, "camera");
  EXPECT_EQ(out->encoding, enc::TYPE_32FC1);
  ASSERT_EQ(out->width, 64u);
  ASSERT_EQ(out->height, 48u);
  const RlResult expected = richardson_lucy(observed, psf.kernel, yaml_options(30));
  const cv::Mat got = cv_bridge::toCvCopy(out)->image;
  EXPECT_LE(max_abs_diff(got, expected.image), 1e-5);
  // It really restored: not the observed image.
  EXPECT_GT(max_abs_diff(got, observed), 1e-2);
}

TEST_F(DeblurTest, Mono16KeepsTheEncoding) {
  const Psf psf = core_psf();
  const cv::Mat observed = blurred_scene(psf.kernel);
  cv::Mat mono16;
  observed.convertTo(mono16, CV_16U, 65535.0);
  const ros::Time stamp = next_stamp();
  image_pub_->publish(image_msg(mono16, enc::MONO16, stamp));  // image first this time
  psf_pub_->publish(psf_msg(psf, stamp));
  const sensor_msgs::ImageConstPtr out = restored(stamp);
  ASSERT_TRUE(out) << "no restored image";
  EXPECT_EQ(out->encoding, enc::MONO16);
  cv::Mat input;
  mono16.convertTo(input, CV_32F, 1.0 / 65535.0);
  const RlResult expected = richardson_lucy(input, psf.kernel, yaml_options(30));
  cv::Mat expected16;
  expected.image.convertTo(expected16, CV_16U, 65535.0);
  const cv::Mat got = cv_bridge::toCvCopy(out)->image;
  // 1e-5 of full scale is below one count: the same float result rounds to the same count.
  EXPECT_LE(max_abs_diff(got, expected16), 65535.0 * 1e-5);
}

TEST_F(DeblurTest, FloatOutputEncodingByParameter) {
  // deblur_drop: output_encoding float, 2000 iterations; a mono16 image comes back as 32FC1.
  const Psf psf = core_psf();
  cv::Mat mono16;
  blurred_scene(psf.kernel).convertTo(mono16, CV_16U, 65535.0);
  const ros::Time stamp = next_stamp();
  drop_psf_pub_->publish(psf_msg(psf, stamp));
  drop_image_pub_->publish(image_msg(mono16, enc::MONO16, stamp));
  const sensor_msgs::ImageConstPtr out = restored(stamp, true);
  ASSERT_TRUE(out) << "no restored image";
  EXPECT_EQ(out->encoding, enc::TYPE_32FC1);
  cv::Mat input;
  mono16.convertTo(input, CV_32F, 1.0 / 65535.0);
  const RlResult expected = richardson_lucy(input, psf.kernel, yaml_options(2000));
  EXPECT_LE(max_abs_diff(cv_bridge::toCvCopy(out)->image, expected.image), 1e-5);
}

TEST_F(DeblurTest, BadPsfIsRefusedAndNothingPublished) {
  const Psf psf = core_psf();
  const cv::Mat observed = blurred_scene(psf.kernel);
  ASSERT_TRUE(wait_for([](Inbox& i) { return i.diag["queue"].count("failed") > 0; }));
  const std::size_t failed0 = counter("queue", "failed");

  std::vector<PSF> bad;
  PSF half = to_msg(psf);  // sums to 0.5
  for (float& v : half.kernel) v *= 0.5f;
  bad.push_back(half);
  PSF wrong_size = to_msg(psf);  // width * height != kernel size
  wrong_size.width += 1;
  bad.push_back(wrong_size);
  Psf wide = psf;  // 80 px wide on a 64 px image
  wide.kernel = cv::Mat(1, 80, CV_32F, cv::Scalar(1.0 / 80));
  bad.push_back(to_msg(wide));

  // One at a time: a burst of three would overflow queue_size 2 (a counted drop, not a refusal).
  std::vector<ros::Time> stamps;
  for (PSF m : bad) {
    const ros::Time stamp = next_stamp();
    stamps.push_back(stamp);
    m.header.stamp = stamp;
    psf_pub_->publish(m);
    image_pub_->publish(image_msg(observed, enc::TYPE_32FC1, stamp));
    const std::size_t n = stamps.size();
    EXPECT_TRUE(wait_for([&](Inbox& i) {
      return i.diag["queue"].count("failed") && std::stoul(i.diag["queue"]["failed"]) >= failed0 + n;
    })) << "bad PSF " << n << " was not counted as failed";
  }
  EXPECT_EQ(counter("queue", "failed"), failed0 + 3);
  for (const ros::Time& s : stamps) EXPECT_FALSE(restored(s, false, 0.2)) << "published for " << s;
  EXPECT_TRUE(wait_until([] { return logged("refused") && logged("psf kernel sum"); }))
      << "no clear warning about the PSF sum";
  {
    std::lock_guard<std::mutex> l(in_->m);
    bool error_level = false;
    for (uint8_t level : in_->diag_levels["queue"]) error_level |= level == 2;
    EXPECT_TRUE(error_level) << "diagnostics never reported the failure";
  }
}

TEST_F(DeblurTest, UnmatchedStampsAreWarnedAndCounted) {
  const Psf psf = core_psf();
  const cv::Mat observed = blurred_scene(psf.kernel);
  ASSERT_TRUE(wait_for([](Inbox& i) { return i.diag["queue"].count("unmatched (sync)") > 0; }));
  const std::size_t unmatched0 = counter("queue", "unmatched (sync)");
  const ros::Time a = next_stamp(), b = next_stamp(), c = next_stamp();
  image_pub_->publish(image_msg(observed, enc::TYPE_32FC1, a));
  psf_pub_->publish(psf_msg(psf, b));  // a PSF of another exposure
  ros::WallDuration(0.2).sleep();
  psf_pub_->publish(psf_msg(psf, c));
  image_pub_->publish(image_msg(observed, enc::TYPE_32FC1, c));
  ASSERT_TRUE(restored(c)) << "the matched pair after the unmatched ones was not restored";
  EXPECT_FALSE(restored(a, false, 0.1));
  EXPECT_FALSE(restored(b, false, 0.1));
  EXPECT_TRUE(wait_for([&](Inbox& i) {
    return std::stoul(i.diag["queue"]["unmatched (sync)"]) >= unmatched0 + 2;
  })) << "the two unmatched messages were not counted";
  EXPECT_TRUE(wait_until([] { return logged("found no partner"); }));
}

TEST_F(DeblurTest, DropPolicyWarnsAndCountsEveryImage) {
  const Psf psf = core_psf();
  const cv::Mat observed = blurred_scene(psf.kernel);
  ASSERT_TRUE(wait_for([](Inbox& i) {
    return i.diag["drop"].count("restored") && i.diag["drop"]["waiting"] == "0" &&
           i.diag["drop"]["restored"] == std::to_string(i.restored_drop.size());
  })) << "deblur_drop not idle";
  const std::size_t restored0 = counter("drop", "restored");
  const std::size_t dropped0 = counter("drop", "dropped (busy)");
  const std::size_t pairs0 = counter("drop", "matched pairs");
  std::size_t outputs0;
  {
    std::lock_guard<std::mutex> l(in_->m);
    outputs0 = in_->restored_drop.size();
    in_->diag_levels["drop"].clear();
  }
  constexpr std::size_t kBurst = 8;
  for (std::size_t k = 0; k < kBurst; ++k) {  // faster than 2000 iterations each
    const ros::Time stamp = next_stamp();
    drop_psf_pub_->publish(psf_msg(psf, stamp));
    drop_image_pub_->publish(image_msg(observed, enc::TYPE_32FC1, stamp));
  }
  // Every image of the burst is accounted for: restored or dropped, nothing else.
  ASSERT_TRUE(wait_for([&](Inbox& i) {
    auto& d = i.diag["drop"];
    return std::stoul(d["matched pairs"]) == pairs0 + kBurst && d["waiting"] == "0" &&
           std::stoul(d["restored"]) + std::stoul(d["dropped (busy)"]) == restored0 + dropped0 + kBurst;
  }, 25.0)) << "the burst was not fully accounted for in the diagnostics: " << [] {
    std::lock_guard<std::mutex> l(in_->m);
    std::string s;
    for (const auto& kv : in_->diag["drop"]) s += kv.first + "=" + kv.second + "; ";
    return s;
  }();
  const std::size_t restored = counter("drop", "restored") - restored0;
  const std::size_t dropped = counter("drop", "dropped (busy)") - dropped0;
  EXPECT_GE(dropped, 1u) << "a burst faster than the restoration dropped nothing";
  EXPECT_GE(restored, 1u);
  EXPECT_TRUE(wait_for([&](Inbox& i) { return i.restored_drop.size() == outputs0 + restored; }));
  {
    std::lock_guard<std::mutex> l(in_->m);
    EXPECT_EQ(in_->restored_drop.size(), outputs0 + restored) << "outputs differ from 'restored'";
  }
  EXPECT_TRUE(wait_until([] { return logged("queue_policy drop"); })) << "no warning for the dropped images";
  EXPECT_TRUE(wait_for([](Inbox& i) {
    for (uint8_t level : i.diag_levels["drop"]) if (level == 1) return true;
    return false;
  })) << "diagnostics never warned about the drops";
}

TEST_F(DeblurTest, DynamicReconfigureSetsIterations) {
  const ReconfigureClient<DeblurConfig> client("/deblur");
  const std::optional<DeblurConfig> current = client.current(ros::Duration(10));
  ASSERT_TRUE(current);
  DeblurConfig config = *current;
  EXPECT_EQ(config.iterations, 30);  // from config/deblur.yaml
  const DeblurConfig original = config;
  config.iterations = 5;
  ASSERT_TRUE(client.set(config));

  const Psf psf = core_psf();
  const cv::Mat observed = blurred_scene(psf.kernel);
  const ros::Time stamp = next_stamp();
  psf_pub_->publish(psf_msg(psf, stamp));
  image_pub_->publish(image_msg(observed, enc::TYPE_32FC1, stamp));
  const sensor_msgs::ImageConstPtr out = restored(stamp);
  ASSERT_TRUE(out);
  const cv::Mat got = cv_bridge::toCvCopy(out)->image;
  EXPECT_LE(max_abs_diff(got, richardson_lucy(observed, psf.kernel, yaml_options(5)).image), 1e-5);
  EXPECT_GT(max_abs_diff(got, richardson_lucy(observed, psf.kernel, yaml_options(30)).image), 1e-4);
  EXPECT_TRUE(wait_for([](Inbox& i) { return i.diag["queue"]["iterations"] == "5"; }));
  ASSERT_TRUE(client.set(original));
}

}  // namespace
}  // namespace erfinv_stage
