#include "erfinv_stage/camera/aravis_camera.hpp"

#include <arpa/inet.h>
#include <arv.h>
#include <linux/if_ether.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "aravis_features.hpp"
#include "erfinv_stage/core/errors.hpp"

namespace erfinv_stage {

namespace {

// GError -> CameraFailure "what: message"; frees the error.
void check(GError* error, const std::string& what) {
  if (!error) return;
  const std::string msg = what + ": " + error->message;
  g_error_free(error);
  throw CameraFailure(msg);
}

struct Encoding {
  const char* encoding;
  int bytes;
  int shift;
};
const char* status_name(ArvBufferStatus s) {
  switch (s) {
    case ARV_BUFFER_STATUS_SUCCESS: return "success";
    case ARV_BUFFER_STATUS_CLEARED: return "cleared";
    case ARV_BUFFER_STATUS_TIMEOUT: return "timeout (not all packets in time)";
    case ARV_BUFFER_STATUS_MISSING_PACKETS: return "missing packets";
    case ARV_BUFFER_STATUS_WRONG_PACKET_ID: return "wrong packet id";
    case ARV_BUFFER_STATUS_SIZE_MISMATCH: return "size mismatch (image larger than the buffer)";
    case ARV_BUFFER_STATUS_FILLING: return "still filling";
    case ARV_BUFFER_STATUS_ABORTED: return "aborted";
    default: return "unknown status";
  }
}

std::optional<Encoding> encoding_of(ArvPixelFormat format) {
  switch (format) {
    case ARV_PIXEL_FORMAT_MONO_8: return Encoding{"mono8", 1, 0};
    case ARV_PIXEL_FORMAT_MONO_12: return Encoding{"mono16", 2, 4};
    case ARV_PIXEL_FORMAT_MONO_16: return Encoding{"mono16", 2, 0};
    default: return std::nullopt;
  }
}

bool can_open_packet_socket() {
  const int fd = socket(PF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (fd < 0) return false;
  close(fd);
  return true;
}

}  // namespace

void enable_fake_interface() { arv_enable_interface("Fake"); }

std::vector<CameraDescription> list_cameras() {
  arv_update_device_list();
  std::vector<CameraDescription> out;
  for (unsigned i = 0; i < arv_get_n_devices(); ++i)
    out.push_back({or_empty(arv_get_device_id(i)), or_empty(arv_get_device_vendor(i)),
                   or_empty(arv_get_device_model(i)), or_empty(arv_get_device_serial_nbr(i)),
                   or_empty(arv_get_device_address(i)), or_empty(arv_get_device_protocol(i)), ""});
  return out;
}

std::string describe(const std::vector<CameraDescription>& cameras) {
  if (cameras.empty()) return "none";
  std::string s;
  for (const auto& c : cameras) {
    if (!s.empty()) s += "; ";
    s += "'" + c.id + "' (" + c.vendor + " " + c.model + ", serial " + c.serial + ", " + c.protocol;
    if (!c.address.empty()) s += " at " + c.address;
    s += ")";
  }
  return s;
}

void copy_pixels(const FrameView& f, std::uint8_t* out) {
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height * f.bytes_per_pixel;
  if (f.shift == 0) {
    std::memcpy(out, f.data, n);
    return;
  }
  const std::size_t pixels = n / 2;
  for (std::size_t i = 0; i < pixels; ++i) {
    std::uint16_t v;
    std::memcpy(&v, f.data + 2 * i, 2);
    v = static_cast<std::uint16_t>(v << f.shift);
    std::memcpy(out + 2 * i, &v, 2);
  }
}

// Whether Aravis lost control of the camera, and why. Shared with the "control-lost" handler:
// Aravis emits it from its heartbeat thread, and an emission under way while the camera is
// destroyed still runs the handler after the disconnect (ASan under the aravis_camera rostest: a
// use-after-free of Impl). The handler's reference goes with its closure, which GLib releases
// only when no emission uses it.
namespace {

struct LostState {
  std::atomic<bool> lost{false};
  std::mutex mutex;  // reason
  std::string reason;

  void mark(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!lost.exchange(true)) reason = why;
  }
};

}  // namespace

struct AravisCamera::Impl {
  ArvCamera* camera = nullptr;
  ArvDevice* device = nullptr;  // owned by camera
  ArvStream* stream = nullptr;
  gulong lost_handler = 0;
  CameraDescription description;

  std::thread thread;
  std::atomic<bool> running{false};
  std::shared_ptr<LostState> lost = std::make_shared<LostState>();
  mutable std::mutex mutex;  // counters
  StreamCounters counters;
  std::uint64_t last_frame_id = 0;
  FrameCallback on_frame;

  void mark_lost(const std::string& why) { lost->mark(why); }

  static void on_control_lost(ArvDevice*, gpointer state) {
    (*static_cast<std::shared_ptr<LostState>*>(state))
        ->mark("Aravis lost control of the camera (no heartbeat answer)");
  }
  static void release_lost_state(gpointer state, GClosure*) {
    delete static_cast<std::shared_ptr<LostState>*>(state);
  }

  void pop_loop() {
    while (running) {
      ArvBuffer* buffer = arv_stream_timeout_pop_buffer(stream, 100000);  // 0.1 s: to see `running`
      if (!buffer) continue;
      handle(buffer);
      arv_stream_push_buffer(stream, buffer);
    }
  }

  void handle(ArvBuffer* buffer) {
    const ArvBufferStatus status = arv_buffer_get_status(buffer);
    const std::uint64_t id = arv_buffer_get_frame_id(buffer);
    {
      std::lock_guard<std::mutex> lock(mutex);
      // GigE Vision 1.x numbers frames 1..65535 (0 is invalid); a jump forward is frames lost.
      if (last_frame_id != 0 && id > last_frame_id + 1) counters.frame_id_gaps += id - last_frame_id - 1;
      if (id != 0) last_frame_id = id;
      if (status == ARV_BUFFER_STATUS_CLEARED) {
        ++counters.unused;
        return;
      }
      if (status != ARV_BUFFER_STATUS_SUCCESS) {
        ++counters.incomplete;
        counters.last_incomplete = status_name(status);
        return;
      }
    }
    const auto enc = encoding_of(arv_buffer_get_image_pixel_format(buffer));
    size_t size = 0;
    const void* data = arv_buffer_get_image_data(buffer, &size);
    FrameView f;
    f.width = static_cast<std::uint32_t>(arv_buffer_get_image_width(buffer));
    f.height = static_cast<std::uint32_t>(arv_buffer_get_image_height(buffer));
    if (!enc || !data ||
        size < static_cast<std::size_t>(f.width) * f.height * static_cast<std::size_t>(enc->bytes)) {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.incomplete;
      counters.last_incomplete = enc ? "short image data" : "pixel format not Mono8/12/16";
      return;
    }
    f.data = static_cast<const std::uint8_t*>(data);
    f.size = size;
    f.encoding = enc->encoding;
    f.bytes_per_pixel = enc->bytes;
    f.shift = enc->shift;
    f.frame_id = id;
    f.camera_ns = static_cast<std::int64_t>(arv_buffer_get_timestamp(buffer));
    f.system_ns = static_cast<std::int64_t>(arv_buffer_get_system_timestamp(buffer));
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.completed;
    }
    on_frame(f);
  }

  void set_enum(const std::string& name, const std::string& value) {
    check_enumeration(read_feature(device, name), value);
    GError* error = nullptr;
    arv_device_set_string_feature_value(device, name.c_str(), value.c_str(), &error);
    check(error, "setting " + name + " = " + value);
  }

  void set_int(const std::string& name, std::int64_t value) {
    check_integer(read_feature(device, name), value);
    GError* error = nullptr;
    arv_device_set_integer_feature_value(device, name.c_str(), value, &error);
    check(error, "setting " + name + " = " + std::to_string(value));
  }

  std::int64_t get_int(const std::string& name) const {
    GError* error = nullptr;
    const std::int64_t v = arv_device_get_integer_feature_value(device, name.c_str(), &error);
    check(error, "reading " + name);
    return v;
  }

  std::string get_enum(const std::string& name) const {
    if (read_feature(device, name).kind == FeatureInfo::Kind::kMissing) return "";
    GError* error = nullptr;
    const char* v = arv_device_get_string_feature_value(device, name.c_str(), &error);
    check(error, "reading " + name);
    return or_empty(v);
  }

  // A float or integer feature (Gain is one or the other): checked, written, read back.
  double set_number(const FeatureInfo& f, double value) {
    check_number(f, value);
    GError* error = nullptr;
    if (f.kind == FeatureInfo::Kind::kInteger)
      arv_device_set_integer_feature_value(device, f.name.c_str(), std::llround(value), &error);
    else
      arv_device_set_float_feature_value(device, f.name.c_str(), value, &error);
    check(error, "setting " + f.name + " = " + number(value));
    return get_number(f);
  }

  double get_number(const FeatureInfo& f) const {
    if (f.kind != FeatureInfo::Kind::kInteger && f.kind != FeatureInfo::Kind::kFloat) return NAN;
    GError* error = nullptr;
    const double v = f.kind == FeatureInfo::Kind::kInteger
                         ? static_cast<double>(arv_device_get_integer_feature_value(device, f.name.c_str(), &error))
                         : arv_device_get_float_feature_value(device, f.name.c_str(), &error);
    check(error, "reading " + f.name);
    return v;
  }

  FeatureInfo exposure_feature() const {
    return first_feature(device, {"ExposureTime", "ExposureTimeAbs"});
  }
  FeatureInfo gain_feature() const { return first_feature(device, {"Gain", "GainRaw", "GainAbs"}); }
};

AravisCamera::AravisCamera(const std::string& id) : impl_(std::make_unique<Impl>()) {
  // By id (or address) first: no discovery round. Then by serial, or the first one found.
  GError* error = nullptr;
  std::string open_id = id;
  std::vector<CameraDescription> found;
  if (!id.empty()) impl_->camera = arv_camera_new(id.c_str(), &error);
  if (!impl_->camera) {
    const std::string why = error ? error->message : "";
    g_clear_error(&error);
    found = list_cameras();
    if (id.empty() && !found.empty()) open_id = found.front().id;
    for (const auto& c : found)
      if (!id.empty() && c.serial == id) open_id = c.id;
    if (open_id != id || id.empty()) {
      if (found.empty()) throw CameraNotFound("no camera found (Aravis lists none)");
      impl_->camera = arv_camera_new(open_id.c_str(), &error);
    }
    if (!impl_->camera) {
      const std::string why2 = error ? error->message : why;
      g_clear_error(&error);
      throw CameraNotFound("camera '" + id + "' not found (" + (why2.empty() ? why : why2) +
                           "); cameras found: " + describe(found));
    }
  }
  impl_->device = arv_camera_get_device(impl_->camera);
  impl_->lost_handler = g_signal_connect_data(
      impl_->device, "control-lost", G_CALLBACK(&Impl::on_control_lost),
      new std::shared_ptr<LostState>(impl_->lost), &Impl::release_lost_state, GConnectFlags(0));
  CameraDescription& d = impl_->description;
  d.id = open_id;
  d.vendor = or_empty(arv_camera_get_vendor_name(impl_->camera, nullptr));
  d.model = or_empty(arv_camera_get_model_name(impl_->camera, nullptr));
  d.serial = or_empty(arv_camera_get_device_serial_number(impl_->camera, nullptr));
  d.protocol = arv_camera_is_gv_device(impl_->camera) ? "GigEVision"
               : arv_camera_is_uv_device(impl_->camera) ? "USB3Vision" : "Fake";
  for (const auto& c : found)
    if (c.id == open_id) d.address = c.address;
}

AravisCamera::~AravisCamera() {
  stop();
  if (impl_->lost_handler) g_signal_handler_disconnect(impl_->device, impl_->lost_handler);
  if (impl_->camera) g_object_unref(impl_->camera);
}

const CameraDescription& AravisCamera::description() const { return impl_->description; }

FeatureInfo AravisCamera::feature(const std::string& name) const {
  return read_feature(impl_->device, name);
}

AppliedSettings AravisCamera::configure(const CameraConfig& c) {
  validate(c);
  Impl& m = *impl_;
  AppliedSettings a;
  // No trigger while the format changes (some cameras lock their geometry while armed).
  if (read_feature(m.device, "TriggerSelector").kind != FeatureInfo::Kind::kMissing)
    m.set_enum("TriggerSelector", "FrameStart");
  m.set_enum("TriggerMode", "Off");
  m.set_enum("PixelFormat", c.pixel_format);
  // Geometry: offsets to 0 first, so that the full width is allowed; then size, then offsets.
  for (const char* o : {"OffsetX", "OffsetY"})
    if (read_feature(m.device, o).writable) m.set_int(o, 0);
  const FeatureInfo w = read_feature(m.device, "Width"), h = read_feature(m.device, "Height");
  const std::int64_t width = c.width > 0 ? c.width : static_cast<std::int64_t>(w.max) - c.offset_x;
  const std::int64_t height = c.height > 0 ? c.height : static_cast<std::int64_t>(h.max) - c.offset_y;
  m.set_int("Width", width);
  m.set_int("Height", height);
  if (c.offset_x != 0 || read_feature(m.device, "OffsetX").writable) m.set_int("OffsetX", c.offset_x);
  if (c.offset_y != 0 || read_feature(m.device, "OffsetY").writable) m.set_int("OffsetY", c.offset_y);
  if (!c.exposure_mode.empty()) m.set_enum("ExposureMode", c.exposure_mode);
  a.exposure = m.exposure_feature();
  if (!std::isnan(c.exposure_time_us)) m.set_number(a.exposure, c.exposure_time_us);
  a.gain = m.gain_feature();
  if (!std::isnan(c.gain)) m.set_number(a.gain, c.gain);
  m.set_enum("TriggerSource", c.trigger_source);
  if (!c.trigger_activation.empty()) m.set_enum("TriggerActivation", c.trigger_activation);
  m.set_enum("TriggerMode", c.trigger_mode);
  if (read_feature(m.device, "AcquisitionMode").writable) m.set_enum("AcquisitionMode", "Continuous");

  // Read back what the camera took.
  a.pixel_format = m.get_enum("PixelFormat");
  const auto enc = encoding_of(static_cast<ArvPixelFormat>(
      arv_camera_get_pixel_format(m.camera, nullptr)));
  a.encoding = enc ? enc->encoding : "";
  a.width = static_cast<int>(m.get_int("Width"));
  a.height = static_cast<int>(m.get_int("Height"));
  a.offset_x = static_cast<int>(m.get_int("OffsetX"));
  a.offset_y = static_cast<int>(m.get_int("OffsetY"));
  a.exposure_mode = m.get_enum("ExposureMode");
  a.exposure = m.exposure_feature();  // bounds can depend on the mode
  a.exposure_time_us = m.get_number(a.exposure);
  a.gain = m.gain_feature();
  a.gain_value = m.get_number(a.gain);
  a.trigger_mode = m.get_enum("TriggerMode");
  a.trigger_source = m.get_enum("TriggerSource");
  a.trigger_activation = m.get_enum("TriggerActivation");
  return a;
}

double AravisCamera::set_exposure_time_us(double us) {
  return impl_->set_number(impl_->exposure_feature(), us);
}

double AravisCamera::set_gain(double gain) { return impl_->set_number(impl_->gain_feature(), gain); }

void AravisCamera::start(int n_buffers, FrameCallback on_frame) {
  Impl& m = *impl_;
  if (m.running) return;
  require_in_range("buffer_count", n_buffers, 2, 256);
  GError* error = nullptr;
  // GigE Vision: the stream's own UDP socket, not Aravis's AF_PACKET ring (its default when the
  // process may open raw sockets, e.g. as root). Until its BPF filter is attached (after a 32 MB
  // MAP_POPULATE: hundreds of ms under load) the ring takes every packet of every interface, and
  // Aravis reads each as GVSP: a stray one sets the frame-id baseline, and the camera's frames up
  // to 99 ids below it are dropped as "late" (or the stray "frames" take every buffer). The camera
  // is connected and triggers work, but no frame ever comes. The kernel delivers to the UDP
  // socket only the packets sent to its port.
  if (arv_camera_is_gv_device(m.camera)) {
    arv_camera_gv_set_stream_options(m.camera, ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED);
    // What Aravis will do (its own test: the option, and whether a raw packet socket opens).
    const bool ring = (arv_gv_device_get_stream_options(ARV_GV_DEVICE(m.device)) &
                       ARV_GV_STREAM_OPTION_PACKET_SOCKET_DISABLED) == 0 && can_open_packet_socket();
    m.description.stream_receiver = ring ? "AF_PACKET ring" : "udp socket";
  }
  m.stream = arv_camera_create_stream(m.camera, nullptr, nullptr, &error);
  if (!m.stream) check(error ? error : g_error_new_literal(ARV_DEVICE_ERROR, 0, "no stream"),
                       "creating the stream");
  const gint payload = arv_camera_get_payload(m.camera, &error);
  check(error, "reading PayloadSize");
  for (int i = 0; i < n_buffers; ++i)
    arv_stream_push_buffer(m.stream, arv_buffer_new_allocate(static_cast<size_t>(payload)));
  m.on_frame = std::move(on_frame);
  m.last_frame_id = 0;
  m.running = true;
  m.thread = std::thread([&m] { m.pop_loop(); });
  arv_camera_start_acquisition(m.camera, &error);
  if (error) {
    stop();
    check(error, "starting the acquisition");
  }
}

void AravisCamera::stop() {
  Impl& m = *impl_;
  if (!m.stream) return;
  m.running = false;
  if (m.thread.joinable()) m.thread.join();
  if (!m.lost->lost) arv_camera_stop_acquisition(m.camera, nullptr);  // a lost camera cannot answer
  guint64 completed = 0, failures = 0, underruns = 0;
  arv_stream_get_statistics(m.stream, &completed, &failures, &underruns);
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.counters.underruns = underruns;
  }
  g_object_unref(m.stream);
  m.stream = nullptr;
}

void AravisCamera::software_trigger() {
  GError* error = nullptr;
  arv_camera_software_trigger(impl_->camera, &error);
  try {
    check(error, "TriggerSoftware");
  } catch (const CameraFailure& e) {
    impl_->mark_lost(e.what());  // no further calls to a camera that does not answer
    throw;
  }
}

std::optional<double> AravisCamera::read_health() {
  Impl& m = *impl_;
  try {
    const FeatureInfo t = read_feature(m.device, "DeviceTemperature");
    if (t.kind == FeatureInfo::Kind::kFloat || t.kind == FeatureInfo::Kind::kInteger)
      return m.get_number(t);
    m.get_int("Width");
  } catch (const CameraFailure& e) {
    m.mark_lost(e.what());
    throw;
  }
  return std::nullopt;
}

bool AravisCamera::lost() const { return impl_->lost->lost; }

std::string AravisCamera::lost_reason() const {
  std::lock_guard<std::mutex> lock(impl_->lost->mutex);
  return impl_->lost->reason;
}

StreamCounters AravisCamera::counters() const {
  Impl& m = *impl_;
  StreamCounters c;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    c = m.counters;
  }
  if (m.stream) {
    guint64 completed = 0, failures = 0, underruns = 0;
    arv_stream_get_statistics(m.stream, &completed, &failures, &underruns);
    c.underruns = underruns;
  }
  return c;
}

void AravisCamera::inject_control_lost() { g_signal_emit_by_name(impl_->device, "control-lost"); }

}  // namespace erfinv_stage
