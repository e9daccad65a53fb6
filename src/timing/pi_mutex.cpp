#include "erfinv_stage/timing/pi_mutex.hpp"

#include <cerrno>
#include <system_error>

namespace erfinv_stage {

namespace {
void check(int err, const char* what) {
  if (err != 0) throw std::system_error(err, std::generic_category(), what);
}
}  // namespace

PiMutex::PiMutex() {
  pthread_mutexattr_t a;
  check(pthread_mutexattr_init(&a), "pthread_mutexattr_init");
  const int err = pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  if (err == 0) check(pthread_mutex_init(&m_, &a), "pthread_mutex_init");
  pthread_mutexattr_destroy(&a);
  check(err, "pthread_mutexattr_setprotocol(PTHREAD_PRIO_INHERIT)");
}

PiMutex::~PiMutex() { pthread_mutex_destroy(&m_); }

void PiMutex::lock() { check(pthread_mutex_lock(&m_), "pthread_mutex_lock"); }

bool PiMutex::try_lock() {
  const int err = pthread_mutex_trylock(&m_);
  if (err == EBUSY) return false;
  check(err, "pthread_mutex_trylock");
  return true;
}

void PiMutex::unlock() { pthread_mutex_unlock(&m_); }

}  // namespace erfinv_stage
