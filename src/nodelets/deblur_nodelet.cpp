// DeblurNodelet: Richardson-Lucy restoration of each long exposure with its PSF.
//
// Inputs (public handle, remappable): camera/image_raw (image_transport) and psf
// (erfinv_stage/PSF; remap to motion_estimator/psf or planner/psf), matched exactly on
// header.stamp (both carry the exposure start) by message_filters.
// Output: ~image_restored (/deblur/image_restored), the same header, in the input encoding
// (~output_encoding: input) or 32FC1/32FC3 (~output_encoding: float).
// Parameters: ~iterations, ~boundary, ~damping, ~accelerate (also dynamic_reconfigure, cfg/Deblur.cfg),
//   ~init (constant | observed; constant = 0.5 as scikit-image), ~threads (0 = all),
//   ~queue_policy (queue | drop): what happens to an image that arrives while one is restored,
//   ~queue_size (queue: the most images waiting; beyond it the oldest waiting is dropped),
//   ~sync_queue_size (message_filters queue).
// Every dropped image or unmatched message is a warning and counted in the diagnostics, with
// the compute time of the last restoration.
#include "erfinv_stage/ros/conversions.hpp"

#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <image_transport/image_transport.h>
#include <image_transport/subscriber_filter.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <boost/bind/bind.hpp>
#include <memory>
#include <mutex>
#include <thread>

#include "erfinv_stage/DeblurConfig.h"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/deconvolution/richardson_lucy.hpp"
#include "erfinv_stage/ros/params.hpp"

namespace erfinv_stage {

namespace enc = sensor_msgs::image_encodings;
using namespace boost::placeholders;

class DeblurNodelet : public nodelet::Nodelet {
 public:
  ~DeblurNodelet() override {
    // Stop every callback source first (each blocks until a running callback returns): the
    // members they use (mutex_, jobs_) are destroyed before them.
    diag_timer_.stop();
    image_sub_.unsubscribe();
    psf_sub_.unsubscribe();
    reconfigure_.reset();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  using SyncPolicy = message_filters::sync_policies::ExactTime<sensor_msgs::Image, PSF>;

  struct Job {
    sensor_msgs::ImageConstPtr image;
    PSF::ConstPtr psf;
  };

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    int sync_queue = 10;
    try {
      RlOptions& o = options_;
      o.iterations = params::get_int_in_range(pnh, "iterations", 30, 1, 2000);
      o.boundary = parse_rl_boundary(params::get_one_of(
          pnh, "boundary", "symmetric", {"zero", "symmetric", "periodic", "taper"}));
      o.damping = params::get_in_range(pnh, "damping", 0.0, 0.0, 1.0);
      o.accelerate = params::get_bool(pnh, "accelerate", false);
      o.init = params::get_one_of(pnh, "init", "constant", {"constant", "observed"}) == "observed"
                   ? RlInit::Observed
                   : RlInit::Constant;
      o.threads = params::get_int_in_range(pnh, "threads", 0, 0, 64);
      drop_when_busy_ = params::get_one_of(pnh, "queue_policy", "queue", {"queue", "drop"}) == "drop";
      queue_size_ = params::get_int_in_range(pnh, "queue_size", 2, 1, 100);
      sync_queue = params::get_int_in_range(pnh, "sync_queue_size", 10, 1, 1000);
      float_output_ =
          params::get_one_of(pnh, "output_encoding", "input", {"input", "float"}) == "float";
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("deblur cannot start: " << e.what());
      throw;
    }

    it_ = std::make_unique<image_transport::ImageTransport>(nh);
    pit_ = std::make_unique<image_transport::ImageTransport>(pnh);
    pub_ = pit_->advertise("image_restored", 2);

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("deblur");
    updater_->add("deblur", this, &DeblurNodelet::diagnose);
    diag_timer_ =
        nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<DeblurConfig>>(reconfigure_mutex_, pnh);
    DeblurConfig initial;
    initial.iterations = options_.iterations;
    initial.boundary = to_string(options_.boundary);
    initial.damping = options_.damping;
    initial.accelerate = options_.accelerate;
    reconfigure_->updateConfig(initial);
    reconfigure_->setCallback([this](DeblurConfig& c, uint32_t) { on_reconfigure(c); });

    worker_ = std::thread([this] { work(); });

    // Transport queues as deep as the sync queue: a burst deeper than them would be lost
    // silently by roscpp before the busy/drop accounting sees it.
    image_sub_.subscribe(*it_, "camera/image_raw", sync_queue);
    psf_sub_.subscribe(nh, "psf", sync_queue);
    sync_ = std::make_unique<message_filters::Synchronizer<SyncPolicy>>(SyncPolicy(sync_queue),
                                                                         image_sub_, psf_sub_);
    sync_->registerCallback(boost::bind(&DeblurNodelet::on_pair, this, _1, _2));
    sync_->registerDropCallback(boost::bind(&DeblurNodelet::on_unmatched, this, _1, _2));
    NODELET_INFO_STREAM("deblur ready: " << options_.iterations << " iterations, boundary "
                        << to_string(options_.boundary) << ", queue policy "
                        << (drop_when_busy_ ? "drop" : "queue") << " (size " << queue_size_ << ")");
  }

  void on_reconfigure(const DeblurConfig& c) {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      options_.boundary = parse_rl_boundary(c.boundary);
    } catch (const std::exception& e) {
      NODELET_ERROR_STREAM("dynamic_reconfigure: " << e.what() << "; boundary unchanged");
    }
    options_.iterations = c.iterations;
    options_.damping = c.damping;
    options_.accelerate = c.accelerate;
  }

  // A message the exact-time synchroniser gave up on (no partner with the same stamp).
  void on_unmatched(const sensor_msgs::ImageConstPtr& image, const PSF::ConstPtr& psf) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++unmatched_;
    NODELET_WARN_STREAM("deblur: the " << (image ? "image" : "PSF") << " stamped "
                        << (image ? image->header.stamp : psf->header.stamp)
                        << " found no partner with the same stamp (image and PSF must both carry "
                           "the exposure start); dropped");
  }

  void on_pair(const sensor_msgs::ImageConstPtr& image, const PSF::ConstPtr& psf) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    if (busy_ || !jobs_.empty()) {
      if (drop_when_busy_) {
        ++dropped_;
        NODELET_WARN_STREAM("deblur busy: dropped the image stamped " << image->header.stamp
                            << " (queue_policy drop; " << dropped_ << " dropped so far)");
        return;
      }
      if (static_cast<int>(jobs_.size()) >= queue_size_) {
        ++dropped_;
        NODELET_WARN_STREAM("deblur busy and " << jobs_.size() << " images waiting (queue_size "
                            << queue_size_ << "): dropped the oldest, stamped "
                            << jobs_.front().image->header.stamp);
        jobs_.pop_front();
      } else {
        NODELET_WARN_STREAM("deblur busy: queued the image stamped " << image->header.stamp << " ("
                            << jobs_.size() + 1 << " waiting)");
      }
    }
    jobs_.push_back({image, psf});
    wake_.notify_one();
  }

  void work() {
    for (;;) {
      Job job;
      RlOptions options;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
        if (stopping_) return;
        job = jobs_.front();
        jobs_.pop_front();
        busy_ = true;
        options = options_;
      }
      std::string error;
      double seconds = 0;
      std::size_t warnings = 0;
      try {
        seconds = restore(job, options, warnings);
      } catch (const InvalidArgument& e) {  // bad input (PSF or image): refused, nothing published
        error = e.what();
        NODELET_WARN_STREAM("deblur: refused the image stamped " << job.image->header.stamp
                            << " and its PSF, not restored, nothing published: " << error);
      } catch (const std::exception& e) {
        error = e.what();
        NODELET_ERROR_STREAM("deblur: image stamped " << job.image->header.stamp
                             << " not restored: " << error);
      }
      std::lock_guard<std::mutex> lock(mutex_);
      busy_ = false;
      if (error.empty()) {
        ++restored_;
        last_seconds_ = seconds;
        total_seconds_ += seconds;
        last_iterations_ = options.iterations;
      } else {
        ++failed_;
        last_error_ = error;
      }
    }
  }

  // Returns the compute time of richardson_lucy().
  double restore(const Job& job, const RlOptions& options, std::size_t& warnings) {
    const sensor_msgs::Image& msg = *job.image;
    cv_bridge::CvImageConstPtr cv = cv_bridge::toCvShare(job.image);
    double scale = 1.0;
    switch (cv->image.depth()) {
      case CV_8U: scale = 1.0 / 255.0; break;
      case CV_16U: scale = 1.0 / 65535.0; break;
      case CV_32F:
      case CV_64F: break;
      default:
        throw InvalidArgument("image depth", cv->image.depth(),
                              "encoding '" + msg.encoding + "' is not supported (8/16-bit or float)");
    }
    cv::Mat observed;
    cv->image.convertTo(observed, CV_32F, scale);
    const Psf psf = from_msg(*job.psf);  // throws unless it sums to 1 and its size is consistent

    const auto t0 = std::chrono::steady_clock::now();
    const RlResult r = richardson_lucy(observed, psf.kernel, options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const std::string& w : r.warnings) NODELET_WARN_STREAM("deblur: " << w);
    warnings = r.warnings.size();

    cv_bridge::CvImage out;
    out.header = msg.header;
    if (float_output_ || cv->image.depth() == CV_32F || cv->image.depth() == CV_64F) {
      out.encoding = r.image.channels() == 1 ? enc::TYPE_32FC1 : enc::TYPE_32FC3;
      if (!float_output_ && cv->image.depth() == CV_64F) {
        out.encoding = msg.encoding;
        r.image.convertTo(out.image, CV_64F);
      } else {
        out.image = r.image;
      }
    } else {
      out.encoding = msg.encoding;  // same channel order: restored per channel
      r.image.convertTo(out.image, cv->image.depth(), 1.0 / scale);  // saturates to the range
    }
    pub_.publish(out.toImageMsg());
    return seconds;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (failed_ > reported_failed_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "last failure: " + last_error_);
    } else if (dropped_ + unmatched_ > reported_dropped_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "images dropped (busy or unmatched)");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, busy_ ? "restoring" : "idle");
    }
    reported_failed_ = failed_;
    reported_dropped_ = dropped_ + unmatched_;
    stat.add("compute time last (s)", last_seconds_);
    stat.add("compute time mean (s)", restored_ ? total_seconds_ / restored_ : 0.0);
    stat.add("iterations", last_iterations_);
    stat.add("boundary", to_string(options_.boundary));
    stat.add("matched pairs", received_);
    stat.add("restored", restored_);
    stat.add("failed", failed_);
    stat.add("dropped (busy)", dropped_);
    stat.add("unmatched (sync)", unmatched_);
    stat.add("waiting", jobs_.size());
    stat.add("queue policy", drop_when_busy_ ? "drop" : "queue");
  }

  RlOptions options_;
  bool drop_when_busy_ = false;
  int queue_size_ = 2;
  bool float_output_ = false;

  std::unique_ptr<image_transport::ImageTransport> it_, pit_;
  image_transport::Publisher pub_;
  image_transport::SubscriberFilter image_sub_;
  message_filters::Subscriber<PSF> psf_sub_;
  std::unique_ptr<message_filters::Synchronizer<SyncPolicy>> sync_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<DeblurConfig>> reconfigure_;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  std::thread worker_;
  bool stopping_ = false, busy_ = false;
  std::size_t received_ = 0, restored_ = 0, failed_ = 0, dropped_ = 0, unmatched_ = 0;
  std::size_t reported_failed_ = 0, reported_dropped_ = 0;
  double last_seconds_ = 0, total_seconds_ = 0;
  int last_iterations_ = 0;
  std::string last_error_;
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::DeblurNodelet, nodelet::Nodelet)
