// One GenICam camera through Aravis (GigE Vision, USB3 Vision, or Aravis's Fake interface):
// opening by id or serial, the configuration with checked values, a stream with a pool of
// buffers popped by a thread of its own, software triggers, temperature, and the camera's loss
// (Aravis's control-lost signal, or a device call that fails). Not copyable; every method but
// the frame callback is called from one thread (CameraSupervisor's).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "erfinv_stage/camera/camera_config.hpp"
#include "erfinv_stage/camera/feature_info.hpp"

namespace erfinv_stage {

struct CameraDescription {
  std::string id, vendor, model, serial, address, protocol;
  // How the stream is received (set by start()): "udp socket" for GigE Vision (never Aravis's
  // AF_PACKET ring, see AravisCamera::start), "" for the others.
  std::string stream_receiver;
};

// The cameras Aravis finds now, and one line listing them ("none" when empty).
std::vector<CameraDescription> list_cameras();
std::string describe(const std::vector<CameraDescription>& cameras);
// Aravis's in-library Fake camera ("Fake_1"): off unless enabled (tests, demos).
void enable_fake_interface();

// No camera answers to the id or serial; what() lists the cameras found.
struct CameraNotFound : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// A device call failed (the camera is gone, or refused a command).
struct CameraFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A complete frame, valid during the callback only.
struct FrameView {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::uint32_t width = 0, height = 0;
  std::string encoding;       // sensor_msgs encoding: mono8 or mono16
  int bytes_per_pixel = 1;
  int shift = 0;              // Mono12: published as mono16, << 4 (12 bits in the high bits)
  std::uint64_t frame_id = 0;
  std::int64_t camera_ns = 0;  // the camera's timestamp (0: none)
  std::int64_t system_ns = 0;  // host time of its arrival (Aravis: CLOCK_REALTIME)
};
// Copies the pixels to `out` (width * height * bytes_per_pixel bytes), shifting Mono12 up.
void copy_pixels(const FrameView& frame, std::uint8_t* out);

struct StreamCounters {
  std::uint64_t completed = 0;      // complete frames delivered
  std::uint64_t incomplete = 0;     // buffers back unfinished: missing packets, timeout, size...
  std::uint64_t underruns = 0;      // frames lost because the pool had no free buffer
  std::uint64_t frame_id_gaps = 0;  // frames the camera numbered but never delivered
  std::string last_incomplete;      // the newest incomplete buffer's status, e.g. "missing packets"
  // Buffers Aravis handed back unfilled (status "cleared": a packet it could not use claimed
  // one; seen now and then on loopback). No frame is lost by it: a lost frame shows as a missed
  // trigger, or a frame id gap.
  std::uint64_t unused = 0;
};

// What configure() set, read back from the camera.
struct AppliedSettings {
  std::string pixel_format, encoding;
  int width = 0, height = 0, offset_x = 0, offset_y = 0;
  std::string exposure_mode;   // "" when the camera has no ExposureMode
  FeatureInfo exposure;        // ExposureTime or ExposureTimeAbs (kMissing when neither)
  double exposure_time_us = NAN;
  FeatureInfo gain;            // Gain, GainRaw or GainAbs (kMissing when none)
  double gain_value = NAN;
  std::string trigger_mode, trigger_source, trigger_activation;
};

class AravisCamera {
 public:
  using FrameCallback = std::function<void(const FrameView&)>;

  // Opens by device id, IP address or serial number; "" opens the first camera. Throws
  // CameraNotFound (listing the cameras found) otherwise.
  explicit AravisCamera(const std::string& id);
  ~AravisCamera();
  AravisCamera(const AravisCamera&) = delete;
  AravisCamera& operator=(const AravisCamera&) = delete;

  const CameraDescription& description() const;
  // Sets every field of `config` (but camera_id, buffer_count). A feature the camera lacks or a
  // value it refuses throws InvalidArgument naming feature, value and what the camera allows;
  // a failed write throws CameraFailure.
  AppliedSettings configure(const CameraConfig& config);
  FeatureInfo feature(const std::string& name) const;
  // Live changes (dynamic_reconfigure): checked like configure(); return the value read back.
  double set_exposure_time_us(double us);
  double set_gain(double gain);

  // Allocates `n_buffers` buffers of the payload size, starts acquisition and the thread that
  // pops them and calls `on_frame` for every complete one (on that thread).
  void start(int n_buffers, FrameCallback on_frame);
  void stop();  // idempotent
  void software_trigger();  // throws CameraFailure
  // DeviceTemperature in deg C, when the camera has it. Throws CameraFailure when the read fails
  // (the health check of a camera without a temperature reads Width).
  std::optional<double> read_health();

  bool lost() const;
  std::string lost_reason() const;
  StreamCounters counters() const;
  // Emits the device's control-lost signal, as Aravis's heartbeat does when a GigE camera stops
  // answering: a fault injected at the device layer (tests).
  void inject_control_lost();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace erfinv_stage
