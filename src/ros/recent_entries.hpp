// Per-capture state keyed by trajectory id, of which only the newest `capacity` captures are
// kept: the mock camera's bookkeeping (mock_capture_jobs, mock_stream_slices) forgets the oldest
// capture first, so a capture whose inputs never all come cannot grow it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <deque>
#include <map>
#include <string>

namespace erfinv_stage {

// The entry of `id`, made (and the oldest beyond `capacity` dropped) when it is new.
template <class Entry>
Entry& recent_entry(std::map<std::string, Entry>& entries, std::deque<std::string>& order,
                    std::size_t capacity, const std::string& id) {
  auto it = entries.find(id);
  if (it != entries.end()) return it->second;
  order.push_back(id);
  while (order.size() > capacity) {
    entries.erase(order.front());
    order.pop_front();
  }
  return entries[id];
}

// Drops the entry of `id` (done with it).
template <class Entry>
void forget_entry(std::map<std::string, Entry>& entries, std::deque<std::string>& order,
                  const std::string& id) {
  entries.erase(id);
  const auto at = std::find(order.begin(), order.end(), id);
  if (at != order.end()) order.erase(at);
}

}  // namespace erfinv_stage
