#include "hal_link.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>
#include <sys/wait.h>

#include "erfinv_stage/timing/drive_backend.hpp"

#ifndef ULAPI
#define ULAPI
#endif
#include <hal.h>

namespace erfinv_stage {

namespace {

std::string hex(int key) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08X", static_cast<unsigned>(key));
  return b;
}

// Names go to a shell: HAL names only (letters, digits, . _ -).
void require_hal_name(const std::string& s) {
  if (s.empty() || s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") != std::string::npos)
    throw BackendError("'" + s + "' is not a HAL name (letters, digits, '.', '_', '-')");
}

// Runs halcmd with its stderr merged; returns its exit status and output.
int halcmd(const std::string& args, std::string* out) {
  const std::string cmd = "halcmd -s " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw BackendError("cannot run halcmd (is linuxcnc-uspace installed?)");
  char buf[512];
  out->clear();
  while (std::fgets(buf, sizeof buf, p)) *out += buf;
  const int st = pclose(p);
  while (!out->empty() && (out->back() == '\n' || out->back() == ' ')) out->pop_back();
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

struct HalLink::Impl {
  int comp = -1;
  hal_stream_t stream{}, sampler{};
  bool stream_ok = false, sampler_ok = false;
  hal_bit_t** estop = nullptr;  // in HAL's shared memory (hal_malloc)
};

HalLink::HalLink(const std::string& component, int streamer, int sampler) : impl_(new Impl) {
  try {
    impl_->comp = hal_init(component.c_str());
    if (impl_->comp < 0)
      throw BackendError("HAL is not running: hal_init(\"" + component + "\") failed (" +
                         std::to_string(impl_->comp) + "); start HAL first (scripts/erfinv_hal config/hal/sim.hal)");
    const int skey = kHalStreamerKey + streamer, ckey = kHalSamplerKey + sampler;
    if (hal_stream_attach(&impl_->stream, impl_->comp, skey, kHalStreamTypes) < 0)
      throw BackendError("HAL stream streamer." + std::to_string(streamer) + " (key " + hex(skey) +
                         ") missing or not of type " + kHalStreamTypes + " (loadrt streamer cfg=" +
                         kHalStreamTypes + ")");
    impl_->stream_ok = true;
    if (hal_stream_attach(&impl_->sampler, impl_->comp, ckey, kHalSamplerTypes) < 0)
      throw BackendError("HAL stream sampler." + std::to_string(sampler) + " (key " + hex(ckey) +
                         ") missing or not of type " + kHalSamplerTypes + " (loadrt sampler cfg=" +
                         kHalSamplerTypes + ")");
    impl_->sampler_ok = true;
    impl_->estop = static_cast<hal_bit_t**>(hal_malloc(sizeof(hal_bit_t*)));
    if (!impl_->estop || hal_pin_bit_newf(HAL_IN, impl_->estop, impl_->comp, "%s.estop", component.c_str()) < 0)
      throw BackendError("cannot export HAL pin " + component + ".estop (is a component of that name loaded twice?)");
    hal_ready(impl_->comp);
  } catch (...) {
    close();
    throw;
  }
}

HalLink::~HalLink() { close(); }

void HalLink::close() {
  if (!impl_) return;
  if (impl_->sampler_ok) hal_stream_detach(&impl_->sampler);
  if (impl_->stream_ok) hal_stream_detach(&impl_->stream);
  if (impl_->comp >= 0) hal_exit(impl_->comp);
  delete impl_;
  impl_ = nullptr;
}

bool HalLink::write(const HalCommand& c) {
  if (!hal_stream_writable(&impl_->stream)) return false;
  hal_stream_data d[4];
  std::memset(d, 0, sizeof d);
  d[0].f = c.x;
  d[1].b = c.trigger;
  d[2].b = c.enable;
  d[3].u = c.tick;
  return hal_stream_write(&impl_->stream, d) == 0;
}

bool HalLink::estop() const { return impl_->estop && **impl_->estop; }

int HalLink::depth() { return hal_stream_depth(&impl_->stream); }
int HalLink::capacity() { return hal_stream_maxdepth(&impl_->stream); }

bool HalLink::read(HalFeedback* f) {
  if (!hal_stream_readable(&impl_->sampler)) return false;
  hal_stream_data d[7];
  unsigned n = 0;
  if (hal_stream_read(&impl_->sampler, d, &n) != 0) return false;
  f->sample = n;
  f->x_fb = d[0].f;
  f->trigger = d[1].b;
  f->counts = d[2].s;
  f->underruns = d[3].s;
  f->tick = d[4].u;
  f->period_ns = d[5].s;
  f->x_cmd = d[6].f;
  return true;
}

std::string HalLink::get(const std::string& name) {
  require_hal_name(name);
  std::string out;
  if (halcmd("getp " + name, &out) != 0 || out.empty())
    throw BackendError("HAL pin or parameter " + name + " is missing (halcmd: " + out + ")");
  return out;
}

void HalLink::set(const std::string& name, const std::string& value) {
  require_hal_name(name);
  require_hal_name(value);
  std::string out;
  if (halcmd("setp " + name + " " + value, &out) != 0)
    throw BackendError("cannot set HAL " + name + " to " + value + " (halcmd: " + out + ")");
}

void HalLink::net(const std::string& signal, const std::string& pin) {
  require_hal_name(signal);
  require_hal_name(pin);
  std::string out;
  if (halcmd("net " + signal + " " + pin, &out) != 0)
    throw BackendError("cannot net HAL pin " + pin + " to signal " + signal + " (halcmd: " + out + ")");
}

bool HalLink::has_signal(const std::string& name) {
  require_hal_name(name);
  std::string out;
  return halcmd("gets " + name, &out) == 0 && !out.empty();
}

std::int64_t HalLink::thread_period_ns(const std::string& name) {
  require_hal_name(name);
  std::string out;
  halcmd("show thread " + name, &out);
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {  // "   1000000  YES   servo ( ... )"
    std::istringstream l(line);
    long long period = 0;
    std::string fp, n;
    if (l >> period >> fp >> n && n == name) return period;
  }
  throw BackendError("HAL thread '" + name + "' is missing (loadrt threads ... name2=" + name + ")");
}

}  // namespace erfinv_stage
