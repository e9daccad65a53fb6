// A bounds check of a serialized ROS message BEFORE roscpp deserialises it. roscpp's
// VectorSerializer resizes an array to its length prefix before it reads a byte of it, so a
// 30-byte JointState whose string[] prefix says 0x33000000 allocates ~27 GB (fuzz_ros_messages).
// MessageLayout walks the bytes along the message's own definition (message_traits::Definition,
// nested types included) and refuses a length prefix that the bytes left cannot hold: an array
// of n elements needs n x (the element's smallest wire size, at least 1 byte). What the
// deserialiser then allocates is bounded by a small multiple of the message's size (at most
// ~8x, for string[]: 4 wire bytes per 32-byte std::string).
//
// Used where OUR code turns bytes into a message (the fuzz harness; any bag or file reader).
// It does not protect live topics and services: roscpp deserialises those before any callback
// of ours runs (README, Security).
#pragma once

#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace erfinv_stage {

class MessageLayout {
 public:
  // Parses `definition` (the gendeps text: the type's fields, then "MSG: pkg/Type" sections);
  // `datatype` ("pkg/Type") names the first section. Throws InvalidArgument on a type it
  // cannot resolve.
  MessageLayout(const std::string& datatype, const std::string& definition);
  ~MessageLayout();
  MessageLayout(MessageLayout&&) noexcept;

  // Throws InvalidArgument naming the field, its length prefix and what the bytes left allow,
  // or when the bytes end inside a field. Trailing bytes are allowed (roscpp ignores them).
  void check(const std::uint8_t* data, std::size_t size) const;

  // The smallest serialized size of the message (every array and string empty), bytes.
  std::size_t min_size() const;

  template <class M>
  static const MessageLayout& of() {
    static const MessageLayout layout(ros::message_traits::datatype<M>(),
                                      ros::message_traits::definition<M>());
    return layout;
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// MessageLayout::of<M>().check, then ros::serialization::deserialize. Throws InvalidArgument
// (a length prefix beyond the bytes) or ros::serialization::StreamOverrunException.
template <class M>
void deserialize_bounded(const std::uint8_t* data, std::size_t size, M& msg) {
  MessageLayout::of<M>().check(data, size);
  ros::serialization::IStream s(const_cast<std::uint8_t*>(data), static_cast<std::uint32_t>(size));
  ros::serialization::deserialize(s, msg);
}

}  // namespace erfinv_stage
