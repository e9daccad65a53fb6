// DeblurNodelet: Richardson-Lucy restoration of each long exposure with its PSF.
//
// Inputs (public handle, remappable): camera/image_raw (image_transport) and psf
// (erfinv_stage/PSF; remap to motion_estimator/psf or planner/psf), matched exactly on
// header.stamp (both carry the exposure start) by message_filters.
// Output: ~image_restored (/deblur/image_restored), the same header, in the input encoding
// (~output_encoding: input) or 32FC1/32FC3 (~output_encoding: float).
// Parameters (config/deblur.yaml, the README's nodelet table): ~iterations, ~boundary, ~damping,
// ~accelerate (also dynamic_reconfigure, cfg/Deblur.cfg), ~init (constant | observed; constant =
// 0.5 as scikit-image), ~threads (0 = all) -- deconvolution/restore.hpp's options and bounds --,
//   ~queue_policy (queue | drop): what happens to an image that arrives while one is restored,
//   ~queue_size (queue: the most images waiting; beyond it the oldest waiting is dropped),
//   ~sync_queue_size (message_filters queue).
// Every dropped image or unmatched message is a warning and counted in the diagnostics, with
// the compute time of the last restoration.
#include "erfinv_stage/core/heap_retention.hpp"
#include "erfinv_stage/ros/conversions.hpp"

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

#include <boost/bind/bind.hpp>
#include <atomic>
#include <memory>
#include <mutex>

#include "erfinv_stage/DeblurConfig.h"
#include "erfinv_stage/core/errors.hpp"
#include "erfinv_stage/deconvolution/restore.hpp"
#include "erfinv_stage/ros/image_conversions.hpp"
#include "erfinv_stage/ros/params.hpp"
#include "erfinv_stage/ros/work_queue.hpp"

namespace erfinv_stage {

using namespace boost::placeholders;

class DeblurNodelet : public nodelet::Nodelet {
 public:
  ~DeblurNodelet() override {
    // Stop every callback source first (each blocks until a running callback returns): the
    // members they use (mutex_, jobs_) are destroyed before them. A running restoration sees
    // shutting_down_ between two RL iterations, so the unload does not wait for all of them.
    shutting_down_ = true;
    diag_timer_.stop();
    image_sub_.unsubscribe();
    psf_sub_.unsubscribe();
    reconfigure_.reset();
    jobs_.stop();
  }

 private:
  using SyncPolicy = message_filters::sync_policies::ExactTime<sensor_msgs::Image, PSF>;

  struct Job {
    sensor_msgs::ImageConstPtr image;
    PSF::ConstPtr psf;
  };

  void onInit() override {
    retain_freed_heap_memory();  // process-wide: the manager's image buffers are reused
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    int sync_queue = 10;
    WorkQueue<Job>::Options queue;
    try {
      options_ = load_restore_options(pnh);
      queue.policy = params::get_one_of(pnh, "queue_policy", "queue", {"queue", "drop"}) == "drop"
                         ? BusyPolicy::Drop
                         : BusyPolicy::Queue;
      queue.capacity = params::get_int_in_range(pnh, "queue_size", 2, 1, 100);
      sync_queue = params::get_int_in_range(pnh, "sync_queue_size", 10, 1, 1000);
      float_output_ =
          params::get_one_of(pnh, "output_encoding", "input", {"input", "float"}) == "float";
    } catch (const std::exception& e) {
      NODELET_FATAL_STREAM("deblur cannot start: " << e.what());
      throw;
    }
    policy_ = queue.policy == BusyPolicy::Drop ? "drop" : "queue";
    queue_size_ = queue.capacity;

    it_ = std::make_unique<image_transport::ImageTransport>(nh);
    pit_ = std::make_unique<image_transport::ImageTransport>(pnh);
    pub_ = pit_->advertise("image_restored", 2);

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("deblur");
    updater_->add("deblur", this, &DeblurNodelet::diagnose);
    diag_timer_ =
        nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { updater_->update(); });

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<DeblurConfig>>(reconfigure_mutex_, pnh);
    DeblurConfig initial = DeblurConfig::__getDefault__();  // its groups' state too (UBSan: a bool)
    initial.iterations = options_.iterations;
    initial.boundary = to_string(options_.boundary);
    initial.damping = options_.damping;
    initial.accelerate = options_.accelerate;
    reconfigure_->updateConfig(initial);
    reconfigure_->setCallback([this](DeblurConfig& c, uint32_t) { on_reconfigure(c); });

    jobs_.start(queue, [this](Job& job) { work(job); });

    // Transport queues as deep as the sync queue: a burst deeper than them would be lost
    // silently by roscpp before the busy/drop accounting sees it.
    image_sub_.subscribe(*it_, "camera/image_raw", sync_queue);
    psf_sub_.subscribe(nh, "psf", sync_queue);
    sync_ = std::make_unique<message_filters::Synchronizer<SyncPolicy>>(SyncPolicy(sync_queue),
                                                                         image_sub_, psf_sub_);
    sync_->registerCallback(boost::bind(&DeblurNodelet::on_pair, this, _1, _2));
    sync_->registerDropCallback(boost::bind(&DeblurNodelet::on_unmatched, this, _1, _2));
    NODELET_INFO_STREAM("deblur ready: " << options_.iterations << " iterations, boundary "
                        << to_string(options_.boundary) << ", queue policy " << policy_
                        << " (size " << queue.capacity << ")");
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
    using Outcome = WorkQueue<Job>::Outcome;
    const WorkQueue<Job>::Pushed p = jobs_.push({image, psf});
    switch (p.outcome) {
      case Outcome::Started: break;
      case Outcome::Queued:
        NODELET_WARN_STREAM("deblur busy: queued the image stamped " << image->header.stamp << " ("
                            << p.waiting << " waiting)");
        break;
      case Outcome::DroppedNew:
        NODELET_WARN_STREAM("deblur busy: dropped the image stamped " << image->header.stamp
                            << " (queue_policy drop; " << jobs_.stats().dropped
                            << " dropped so far)");
        break;
      case Outcome::DroppedOldest:
        NODELET_WARN_STREAM("deblur busy and " << p.waiting << " images waiting (queue_size "
                            << queue_size_ << "): dropped the oldest, stamped "
                            << p.dropped->image->header.stamp);
        break;
    }
  }

  void work(const Job& job) {
    RestoreOptions options;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      options = options_;
    }
    options.cancelled = [this] { return shutting_down_.load() || !ros::ok(); };
    std::string error;
    double seconds = 0;
    try {
      seconds = restore_and_publish(job, options);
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

  // Returns the compute time of the restoration.
  double restore_and_publish(const Job& job, const RestoreOptions& options) {
    const sensor_msgs::Image& msg = *job.image;
    const cv::Mat observed = image_to_float(msg);
    const Psf psf = from_msg(*job.psf);  // throws unless it sums to 1 and its size is consistent
    const RestoreResult r = restore(observed, psf.kernel, options);
    if (r.cancelled) throw std::runtime_error("shutting down: restoration cancelled after " +
                                              std::to_string(r.iterations) + " iterations");
    for (const std::string& w : r.warnings) NODELET_WARN_STREAM("deblur: " << w);
    // Float output, or a 32-bit float input: 32FC<n>; otherwise the input's encoding (per
    // channel, the same channel order), saturating to its range.
    const bool float_in = msg.encoding.rfind("32F", 0) == 0;
    const std::string encoding = float_output_ || float_in ? float_encoding(r.image.channels())
                                                           : msg.encoding;
    pub_.publish(float_to_image(r.image, msg.header, encoding));
    return r.seconds;
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    const WorkQueue<Job>::Stats q = jobs_.stats();
    std::lock_guard<std::mutex> lock(mutex_);
    if (failed_ > reported_failed_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "last failure: " + last_error_);
    } else if (q.dropped + unmatched_ > reported_dropped_) {
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "images dropped (busy or unmatched)");
    } else {
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, q.busy ? "restoring" : "idle");
    }
    reported_failed_ = failed_;
    reported_dropped_ = q.dropped + unmatched_;
    stat.add("compute time last (s)", last_seconds_);
    stat.add("compute time mean (s)", restored_ ? total_seconds_ / restored_ : 0.0);
    stat.add("iterations", last_iterations_);
    stat.add("boundary", to_string(options_.boundary));
    stat.add("matched pairs", q.received);
    stat.add("restored", restored_);
    stat.add("failed", failed_);
    stat.add("dropped (busy)", q.dropped);
    stat.add("unmatched (sync)", unmatched_);
    stat.add("waiting", q.waiting);
    stat.add("queue policy", policy_);
  }

  RestoreOptions options_;
  bool float_output_ = false;
  std::string policy_;
  std::size_t queue_size_ = 2;

  std::unique_ptr<image_transport::ImageTransport> it_, pit_;
  image_transport::Publisher pub_;
  image_transport::SubscriberFilter image_sub_;
  message_filters::Subscriber<PSF> psf_sub_;
  std::unique_ptr<message_filters::Synchronizer<SyncPolicy>> sync_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Timer diag_timer_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<DeblurConfig>> reconfigure_;

  std::mutex mutex_;  // options_ and the counters below
  std::size_t restored_ = 0, failed_ = 0, unmatched_ = 0;
  std::size_t reported_failed_ = 0, reported_dropped_ = 0;
  double last_seconds_ = 0, total_seconds_ = 0;
  int last_iterations_ = 0;
  std::string last_error_;
  std::atomic<bool> shutting_down_{false};
  WorkQueue<Job> jobs_;  // last: its worker uses the members above
};

}  // namespace erfinv_stage

PLUGINLIB_EXPORT_CLASS(erfinv_stage::DeblurNodelet, nodelet::Nodelet)
