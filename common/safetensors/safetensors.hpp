// Minimal safetensors reader/writer: 8-byte little-endian header length, JSON header, raw data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace srmt::safetensors {

enum class Dtype { kF32, kF64, kU8, kI32, kI64 };

// Name as written in the header ("F32", ...).
const char* DtypeName(Dtype dtype);
// Bytes per element.
std::size_t DtypeSize(Dtype dtype);
// Parses a header dtype name; throws util::CheckError on an unknown one.
Dtype ParseDtype(const std::string& name);

// One tensor of a loaded file; `data` points into the file's buffer.
struct Tensor {
  Dtype dtype = Dtype::kF32;
  std::vector<int64_t> shape;
  std::span<const std::byte> data;

  int64_t numel() const;
  // Copies the data out as T; checks that T matches dtype.
  template <typename T>
  std::vector<T> ToVector() const;
};

// A whole safetensors file held in memory, validated on load.
class File {
 public:
  // Reads and validates `path`; throws util::CheckError naming the file and the problem on any
  // truncation, bad JSON, unknown dtype, size mismatch, or overlapping/out-of-order offsets.
  static File Read(const std::string& path);
  // Same, from bytes already in memory (`what` names the source in messages).
  static File Parse(std::vector<std::byte> bytes, const std::string& what);

  bool Has(const std::string& name) const { return tensors_.count(name) != 0; }
  // Throws util::CheckError if absent.
  const Tensor& Get(const std::string& name) const;
  const std::map<std::string, Tensor>& tensors() const { return tensors_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

 private:
  std::vector<std::byte> bytes_;
  std::map<std::string, Tensor> tensors_;
  std::map<std::string, std::string> metadata_;
};

// A tensor to write; `data` must hold numel * DtypeSize(dtype) bytes.
struct TensorRef {
  std::string name;
  Dtype dtype = Dtype::kF32;
  std::vector<int64_t> shape;
  const void* data = nullptr;
};

// Serialises tensors (written in the given order) and metadata.
std::vector<std::byte> Serialize(const std::vector<TensorRef>& tensors,
                                 const std::map<std::string, std::string>& metadata);
// Writes atomically: a temporary file beside `path`, fsync, rename.
void Write(const std::string& path, const std::vector<TensorRef>& tensors,
           const std::map<std::string, std::string>& metadata = {});

}  // namespace srmt::safetensors
