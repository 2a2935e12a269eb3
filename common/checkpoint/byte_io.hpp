// A compact binary encoding for checkpointed state (learner, actors): fixed-width numbers and
// length-prefixed arrays appended to a string, read back by a reader that refuses truncated,
// overlong or misaligned input with a CheckpointError naming what it was reading.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "common/checkpoint/checkpoint_error.hpp"

namespace srmt::checkpoint {

// Numbers are stored in the machine's byte order, which every supported host shares.
static_assert(std::endian::native == std::endian::little, "state files are little-endian");

class ByteWriter {
 public:
  template <typename T>
  requires std::is_arithmetic_v<T>
  void Put(T value) { buf_.append(reinterpret_cast<const char*>(&value), sizeof(T)); }
  // A 4-character section tag, checked by ByteReader::ExpectTag (catches decoding drift).
  void PutTag(std::string_view tag) {
    uint32_t t = 0;
    std::memcpy(&t, tag.data(), std::min<size_t>(4, tag.size()));
    Put(t);
  }
  // u64 element count, then the elements.
  template <typename T>
  requires std::is_arithmetic_v<T>
  void PutVector(const T* data, size_t n) {
    Put<uint64_t>(n);
    buf_.append(reinterpret_cast<const char*>(data), n * sizeof(T));
  }
  template <typename T>
  void PutVector(const std::vector<T>& v) {
    PutVector(v.data(), v.size());
  }
  void PutString(std::string_view s) {
    Put<uint64_t>(s.size());
    buf_.append(s);
  }

  const std::string& bytes() const { return buf_; }
  std::string Take() { return std::move(buf_); }

 private:
  std::string buf_;
};

class ByteReader {
 public:
  // `what` names the input in errors (a file name, "actor state").
  ByteReader(std::string_view data, std::string what) : data_(data), what_(std::move(what)) {}

  template <typename T>
  requires std::is_arithmetic_v<T> T Get() {
    Need(sizeof(T), "a number");
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  void ExpectTag(std::string_view tag) {
    const size_t at = pos_;
    const uint32_t got = Get<uint32_t>();
    uint32_t want = 0;
    std::memcpy(&want, tag.data(), std::min<size_t>(4, tag.size()));
    if (got != want) {
      throw CheckpointError(what_ + ": expected section '" + std::string(tag) + "' at byte " +
                            std::to_string(at) + " (the state is damaged or of another format)");
    }
  }
  template <typename T>
  requires std::is_arithmetic_v<T> std::vector<T> GetVector() {
    const uint64_t n = Get<uint64_t>();
    if (n > (data_.size() - pos_) / sizeof(T)) Need(n * sizeof(T), "an array");
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  // An array that must have exactly `n` elements (a buffer of a known shape).
  template <typename T>
  requires std::is_arithmetic_v<T> std::vector<T> GetVector(size_t n, std::string_view name) {
    std::vector<T> v = GetVector<T>();
    if (v.size() != n) {
      throw CheckpointError(what_ + ": " + std::string(name) + " has " + std::to_string(v.size()) +
                            " elements, expected " + std::to_string(n));
    }
    return v;
  }
  std::string GetString() {
    const uint64_t n = Get<uint64_t>();
    Need(n, "a string");
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }

  size_t remaining() const { return data_.size() - pos_; }
  // Throws unless everything was read.
  void ExpectEnd() const {
    if (pos_ != data_.size()) {
      throw CheckpointError(what_ + ": " + std::to_string(data_.size() - pos_) +
                            " unexpected bytes after the state");
    }
  }
  const std::string& what() const { return what_; }

 private:
  void Need(uint64_t n, const char* item) const {
    if (n > data_.size() - pos_) {
      throw CheckpointError(what_ + ": truncated: " + item + " of " + std::to_string(n) +
                            " bytes at byte " + std::to_string(pos_) + ", only " +
                            std::to_string(data_.size() - pos_) + " left");
    }
  }

  std::string_view data_;
  size_t pos_ = 0;
  std::string what_;
};

}  // namespace srmt::checkpoint
