// Two message streams matched by a key (e.g. the trajectory id): whichever half of a pair comes
// first waits for its partner, and the partner completes the pair. Only the last `capacity`
// unmatched halves of each stream are kept (the one waiting longest goes first), so a stream
// without partners (a move without a trigger, or the reverse) cannot grow memory. A half whose
// key is already waiting replaces it. Not thread-safe: the caller holds its lock. ROS-free.
#pragma once

#include <algorithm>
#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace erfinv_stage {

template <class First, class Second>
class PairByKey {
 public:
  explicit PairByKey(std::size_t capacity = 8) : capacity_(capacity ? capacity : 1) {}

  // The pair when `key`'s second half is waiting, else nothing (`first` waits).
  std::optional<std::pair<First, Second>> add_first(const std::string& key, const First& first) {
    std::optional<Second> partner = seconds_.take(key);
    if (!partner) {
      firsts_.put(key, first, capacity_);
      return std::nullopt;
    }
    return std::make_pair(first, std::move(*partner));
  }
  std::optional<std::pair<First, Second>> add_second(const std::string& key, const Second& second) {
    std::optional<First> partner = firsts_.take(key);
    if (!partner) {
      seconds_.put(key, second, capacity_);
      return std::nullopt;
    }
    return std::make_pair(std::move(*partner), second);
  }

  std::size_t waiting_first() const { return firsts_.items.size(); }
  std::size_t waiting_second() const { return seconds_.items.size(); }

 private:
  template <class T>
  struct Waiting {
    std::map<std::string, T> items;
    std::deque<std::string> order;  // keys, oldest first

    std::optional<T> take(const std::string& key) {
      auto it = items.find(key);
      if (it == items.end()) return std::nullopt;
      std::optional<T> value(std::move(it->second));
      items.erase(it);
      order.erase(std::find(order.begin(), order.end(), key));
      return value;
    }
    void put(const std::string& key, const T& value, std::size_t capacity) {
      take(key);
      items.emplace(key, value);
      order.push_back(key);
      while (items.size() > capacity) {
        items.erase(order.front());
        order.pop_front();
      }
    }
  };

  std::size_t capacity_;
  Waiting<First> firsts_;
  Waiting<Second> seconds_;
};

}  // namespace erfinv_stage
