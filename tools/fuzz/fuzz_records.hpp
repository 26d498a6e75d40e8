// Framing of the multi-message fuzz inputs: a sequence of records, each
//   tag (1 byte) | length (2 bytes, little-endian) | length bytes of payload
// (a last record shorter than its length takes what is left). The tag says where the payload
// goes (which channel, how much time passes); the payload is handed over unchanged, so every
// byte a decoder sees is the fuzzer's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ilogmr::fuzz {

//! One record of a fuzz input.
struct Record {
  std::uint8_t tag = 0;                //!< what the target does with it
  const std::uint8_t* data = nullptr;  //!< payload (inside the input)
  std::size_t size = 0;                //!< [bytes] payload length
};

//! Splits an input into records.
class RecordReader {
 public:
  RecordReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  //! Next record; false at the end of the input.
  bool next(Record& r) {
    if (end_ - p_ < 3) return false;
    r.tag = p_[0];
    std::size_t n = static_cast<std::size_t>(p_[1]) | (static_cast<std::size_t>(p_[2]) << 8);
    p_ += 3;
    const auto left = static_cast<std::size_t>(end_ - p_);
    if (n > left) n = left;
    r.data = p_;
    r.size = n;
    p_ += n;
    return true;
  }

 private:
  const std::uint8_t* p_;
  const std::uint8_t* end_;
};

//! Appends one record (seed generation).
inline void append_record(std::vector<std::uint8_t>& out, std::uint8_t tag, const void* data, std::size_t n) {
  out.push_back(tag);
  out.push_back(static_cast<std::uint8_t>(n & 0xff));
  out.push_back(static_cast<std::uint8_t>((n >> 8) & 0xff));
  const auto* b = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), b, b + n);
}

//! Appends an LCM message, encoded, as one record (seed generation).
template <class Msg>
void append_message(std::vector<std::uint8_t>& out, std::uint8_t tag, const Msg& m) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  append_record(out, tag, buf.data(), buf.size());
}

}  // namespace ilogmr::fuzz
