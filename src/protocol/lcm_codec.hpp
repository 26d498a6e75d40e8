// Checked decoding and allocation-free encoding of LCM messages.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace ilogmr {

//! Decodes `size` bytes into `out`. True only if the message decodes and consumes exactly the
//! bytes received (a longer or shorter buffer is a different or corrupt message).
template <class Msg>
bool decode_exact(const void* data, std::int64_t size, Msg& out) {
  if (data == nullptr || size <= 0 || size > (1 << 24)) return false;
  const int n = out.decode(data, 0, static_cast<int>(size));
  return n == static_cast<int>(size);
}

//! A preallocated buffer to encode a fixed-size message into; publish with the raw
//! lcm::LCM::publish(channel, data(), size()) so nothing allocates per message.
template <std::size_t Capacity>
class EncodeBuffer {
 public:
  //! Encodes msg; returns false (and size() == 0) if it does not fit.
  template <class Msg>
  bool encode(const Msg& msg) {
    const int need = msg.getEncodedSize();
    if (need <= 0 || static_cast<std::size_t>(need) > Capacity) {
      size_ = 0;
      return false;
    }
    size_ = msg.encode(bytes_.data(), 0, need);
    if (size_ != need) size_ = 0;
    return size_ > 0;
  }
  const std::uint8_t* data() const { return bytes_.data(); }
  unsigned int size() const { return static_cast<unsigned int>(size_ > 0 ? size_ : 0); }

 private:
  std::array<std::uint8_t, Capacity> bytes_{};
  int size_ = 0;
};

}  // namespace ilogmr
