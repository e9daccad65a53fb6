// The stage driver's side of LinuxCNC HAL (userspace component, ULAPI): one component, the
// streamer FIFO it writes (one sample per servo tick) and the sampler FIFO it reads (what the
// servo thread saw each tick). halcmd reads and sets other components' pins and parameters at
// start-up. Internal to the HAL executor; one thread uses the FIFOs at a time.
#pragma once

#include <cstdint>
#include <string>

namespace erfinv_stage {

// FIFO keys of LinuxCNC's streamer and sampler components, stream N at key + N.
constexpr int kHalStreamerKey = 0x48535430;
constexpr int kHalSamplerKey = 0x48534130;
// The column types the driver needs (config/hal/sim.hal):
//   streamer: position (f, mm in HAL's frame), trigger (b), enable (b), stream tick (u)
//   sampler:  position-fb (f), trigger (b), counts (s), streamer underruns (s), stream tick (u),
//             the servo thread's time since its last run (s, ns: timedelta.N.out), the position
//             command the streamer put out (f)
constexpr const char* kHalStreamTypes = "fbbu";
constexpr const char* kHalSamplerTypes = "fbssusf";

struct HalCommand {  // one streamer sample
  double x = 0;
  bool trigger = false, enable = false;
  std::uint32_t tick = 0;
};

struct HalFeedback {  // one sampler sample
  std::uint32_t sample = 0;  // the sampler's running number: one per servo tick
  double x_fb = 0;
  bool trigger = false;
  std::int32_t counts = 0, underruns = 0;
  std::uint32_t tick = 0;  // the stream tick the streamer played on this servo tick
  std::int32_t period_ns = 0;  // since the servo thread's last run (late ticks: > T)
  double x_cmd = 0;            // the streamer's position output (HAL mm)
};

class HalLink {
 public:
  // hal_init(component), attaches both FIFOs (checking their types), exports the input pin
  // <component>.estop (bit: TRUE = e-stop pressed; net it to the machine's e-stop chain), hal_ready.
  // Throws BackendError with one line naming what is missing.
  HalLink(const std::string& component, int streamer, int sampler);
  ~HalLink();
  HalLink(const HalLink&) = delete;
  HalLink& operator=(const HalLink&) = delete;

  bool write(const HalCommand& c);  // false (nothing written) when the FIFO is full: never blocks
  int depth();                      // samples queued in the streamer FIFO
  int capacity();
  bool read(HalFeedback* f);        // false when no sample is waiting
  bool estop() const;               // the <component>.estop pin; any thread

  // halcmd getp NAME (pins and parameters); throws BackendError naming the pin when absent.
  static std::string get(const std::string& name);
  // halcmd net SIGNAL PIN (adds the pin to the signal); throws BackendError with halcmd's message.
  static void net(const std::string& signal, const std::string& pin);
  // halcmd setp NAME VALUE; throws BackendError with halcmd's message.
  static void set(const std::string& name, const std::string& value);
  // True when HAL has the signal `name` (halcmd gets).
  static bool has_signal(const std::string& name);
  // The period of HAL thread `name` in ns; throws BackendError when there is no such thread.
  static std::int64_t thread_period_ns(const std::string& name);

 private:
  void close();
  struct Impl;
  Impl* impl_;
};

}  // namespace erfinv_stage
