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

//! Outcome of decode_checked(), in the order the checks run.
enum class DecodeResult : int {
  kOk = 0,       //!< decoded, every byte consumed
  kLength,       //!< not the type's encoded size (refused before looking at the bytes)
  kFingerprint,  //!< the first 8 bytes are not the type's fingerprint (refused without decoding)
  kDecode,       //!< right size and fingerprint, but the decoder refused it
};

//! The encoded size of a message type whose every field has a fixed size (all of this project's
//! types), fingerprint included; computed once.
template <class Msg>
std::int64_t fixed_encoded_size() {
  static const std::int64_t size = Msg{}.getEncodedSize();
  return size;
}

//! Decodes `size` bytes into `out` only after the cheap checks: the size must be the type's
//! fixed encoded size and the bytes must start with its 8-byte big-endian fingerprint. A flood of
//! garbage thus costs a comparison per message, never a decode. For fixed-size types only.
template <class Msg>
DecodeResult decode_checked(const void* data, std::int64_t size, Msg& out) {
  if (data == nullptr || size != fixed_encoded_size<Msg>()) return DecodeResult::kLength;
  const auto* b = static_cast<const std::uint8_t*>(data);
  std::uint64_t fp = 0;
  for (int i = 0; i < 8; ++i) fp = (fp << 8) | b[i];
  if (fp != static_cast<std::uint64_t>(Msg::getHash())) return DecodeResult::kFingerprint;
  return decode_exact(data, size, out) ? DecodeResult::kOk : DecodeResult::kDecode;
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
