// safetensors parsing with full validation, and atomic writing.
#include "common/safetensors/safetensors.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/util/check.hpp"
#include "common/util/checked.hpp"
#include "common/util/enum_names.hpp"
#include "common/util/json_input.hpp"
#include "common/util/regular_file.hpp"

namespace srmt::safetensors {

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian");

namespace {

// In Dtype order.
constexpr const char* kDtypeNames[] = {"F32", "F64", "U8", "I32", "I64"};

}  // namespace

const char* DtypeName(Dtype dtype) { return util::NameIn(kDtypeNames, dtype); }

std::size_t DtypeSize(Dtype dtype) {
  switch (dtype) {
    case Dtype::kF32:
    case Dtype::kI32:
      return 4;
    case Dtype::kF64:
    case Dtype::kI64:
      return 8;
    case Dtype::kU8:
      return 1;
  }
  return 0;
}

namespace {

// Why `name` is not a dtype this reader takes: the format's other dtypes (safetensors' Dtype
// enum) are valid files of types we do not read; anything else is not a dtype at all.
std::string DtypeProblem(const std::string& name) {
  for (const char* other :
       {"BOOL", "I8", "I16", "U16", "F16", "BF16", "U32", "U64", "F8_E4M3", "F8_E5M2"}) {
    if (name == other) {
      return fmt::format(
          "dtype {} is not supported here (F32, F64, U8, I32 and I64 are): convert it to F32",
          name);
    }
  }
  return fmt::format("unknown safetensors dtype '{}'", name);
}

}  // namespace

Dtype ParseDtype(const std::string& name) {
  const std::optional<Dtype> dtype = util::ValueIn<Dtype>(kDtypeNames, name);
  SRMT_CHECK(dtype.has_value(), "{}", DtypeProblem(name));
  return *dtype;
}

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

template <typename T>
static Dtype DtypeOf();
template <>
Dtype DtypeOf<float>() {
  return Dtype::kF32;
}
template <>
Dtype DtypeOf<double>() {
  return Dtype::kF64;
}
template <>
Dtype DtypeOf<uint8_t>() {
  return Dtype::kU8;
}
template <>
Dtype DtypeOf<int32_t>() {
  return Dtype::kI32;
}
template <>
Dtype DtypeOf<int64_t>() {
  return Dtype::kI64;
}

template <typename T>
std::vector<T> Tensor::ToVector() const {
  SRMT_CHECK(dtype == DtypeOf<T>(), "tensor has dtype {}, asked for {}", DtypeName(dtype),
             DtypeName(DtypeOf<T>()));
  std::vector<T> out(static_cast<std::size_t>(numel()));
  if (!out.empty()) std::memcpy(out.data(), data.data(), data.size());
  return out;
}
template std::vector<float> Tensor::ToVector<float>() const;
template std::vector<double> Tensor::ToVector<double>() const;
template std::vector<uint8_t> Tensor::ToVector<uint8_t>() const;
template std::vector<int32_t> Tensor::ToVector<int32_t>() const;
template std::vector<int64_t> Tensor::ToVector<int64_t>() const;

File File::Read(const std::string& path) {
  if (const std::string why = util::NotAReadableFile(path, "safetensors file"); !why.empty()) {
    throw util::CheckError(why);  // the type every other refusal of File::Read has
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  SRMT_CHECK(in.good(), "cannot open safetensors file '{}'", path);
  const auto size = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  std::vector<std::byte> bytes(size);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  SRMT_CHECK(in.good() || size == 0, "cannot read safetensors file '{}'", path);
  return Parse(std::move(bytes), path);
}

File File::Parse(std::vector<std::byte> bytes, const std::string& what) {
  File f;
  f.bytes_ = std::move(bytes);
  const std::size_t size = f.bytes_.size();
  SRMT_CHECK(size >= 8, "'{}' is truncated: {} bytes, no 8-byte header length", what, size);
  uint64_t header_len = 0;
  std::memcpy(&header_len, f.bytes_.data(), 8);
  // A safetensors file opens with its JSON header's length and then '{': anything else (a YAML
  // config, a text file, another format) is not one, whatever its first 8 bytes say.
  SRMT_CHECK(size < 9 || static_cast<char>(f.bytes_[8]) == '{',
             "'{}' is not a safetensors file (its header does not start with a JSON object)", what);
  SRMT_CHECK(header_len <= size - 8, "'{}' is truncated: header of {} bytes but only {} follow",
             what, header_len, size - 8);
  const char* hp = reinterpret_cast<const char*>(f.bytes_.data() + 8);
  nlohmann::json header;
  try {
    header = util::ParseJson(std::string_view(hp, header_len), "header");
  } catch (const std::invalid_argument& e) {
    SRMT_CHECK(false, "'{}' has an invalid JSON header: {}", what, e.what());
  }
  SRMT_CHECK(header.is_object(), "'{}': header is not a JSON object", what);
  const std::byte* data = f.bytes_.data() + 8 + header_len;
  const std::size_t data_size = size - 8 - header_len;

  struct Span {
    uint64_t begin, end;
    std::string name;
  };
  std::vector<Span> spans;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (it.key() == "__metadata__") {
      SRMT_CHECK(it->is_object(), "'{}': __metadata__ is not an object", what);
      for (auto m = it->begin(); m != it->end(); ++m) {
        SRMT_CHECK(m->is_string(), "'{}': metadata '{}' is not a string", what, m.key());
        f.metadata_[m.key()] = m->get<std::string>();
      }
      continue;
    }
    const std::string& name = it.key();
    const auto& e = *it;
    SRMT_CHECK(
        e.is_object() && e.contains("dtype") && e.contains("shape") && e.contains("data_offsets"),
        "'{}': tensor '{}' lacks dtype, shape or data_offsets", what, name);
    Tensor t;
    SRMT_CHECK(e["dtype"].is_string(), "'{}': tensor '{}' dtype is not a string", what, name);
    try {
      t.dtype = ParseDtype(e["dtype"].get<std::string>());
    } catch (const util::CheckError&) {
      SRMT_CHECK(false, "'{}': tensor '{}' has {}", what, name,
                 DtypeProblem(e["dtype"].get<std::string>()));
    }
    SRMT_CHECK(e["shape"].is_array(), "'{}': tensor '{}' shape is not an array", what, name);
    for (const auto& s : e["shape"]) {
      SRMT_CHECK(s.is_number_integer() && s.get<int64_t>() >= 0,
                 "'{}': tensor '{}' has a bad shape entry", what, name);
      t.shape.push_back(s.get<int64_t>());
    }
    const auto& off = e["data_offsets"];
    SRMT_CHECK(off.is_array() && off.size() == 2 && off[0].is_number_unsigned() &&
                   off[1].is_number_unsigned(),
               "'{}': tensor '{}' data_offsets must be two non-negative integers", what, name);
    const uint64_t b = off[0].get<uint64_t>(), en = off[1].get<uint64_t>();
    SRMT_CHECK(b <= en, "'{}': tensor '{}' has data_offsets [{}, {}] out of order", what, name, b,
               en);
    SRMT_CHECK(en <= data_size,
               "'{}' is truncated: tensor '{}' ends at byte {} of the data but only {} are there",
               what, name, en, data_size);
    uint64_t expect = 0;
    try {
      expect = util::CheckedProduct(t.shape, DtypeSize(t.dtype), "shape");
    } catch (const std::invalid_argument&) {
      SRMT_CHECK(false, "'{}': tensor '{}' has a shape whose byte count does not fit in 64 bits",
                 what, name);
    }
    SRMT_CHECK(en - b == expect, "'{}': tensor '{}' has {} bytes, its shape and dtype need {}",
               what, name, en - b, expect);
    t.data = std::span<const std::byte>(data + b, en - b);
    spans.push_back({b, en, name});
    f.tensors_[name] = std::move(t);
  }
  std::sort(spans.begin(), spans.end(), [](const Span& a, const Span& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;  // empty ones first
  });
  uint64_t pos = 0;
  for (const Span& s : spans) {
    SRMT_CHECK(s.begin >= pos, "'{}': tensor '{}' overlaps the previous tensor's data", what,
               s.name);
    SRMT_CHECK(s.begin == pos, "'{}': a gap precedes tensor '{}' in the data", what, s.name);
    pos = s.end;
  }
  SRMT_CHECK(pos == data_size, "'{}': {} trailing bytes after the last tensor", what,
             data_size - pos);
  return f;
}

const Tensor& File::Get(const std::string& name) const {
  auto it = tensors_.find(name);
  SRMT_CHECK(it != tensors_.end(), "safetensors file has no tensor '{}'", name);
  return it->second;
}

std::vector<std::byte> Serialize(const std::vector<TensorRef>& tensors,
                                 const std::map<std::string, std::string>& metadata) {
  nlohmann::ordered_json header = nlohmann::ordered_json::object();
  if (!metadata.empty()) header["__metadata__"] = metadata;
  uint64_t pos = 0;
  for (const TensorRef& t : tensors) {
    int64_t n = 1;
    for (int64_t s : t.shape) n *= s;
    const uint64_t nbytes = static_cast<uint64_t>(n) * DtypeSize(t.dtype);
    SRMT_CHECK(!header.contains(t.name), "duplicate tensor name '{}'", t.name);
    header[t.name] = {
        {"dtype", DtypeName(t.dtype)}, {"shape", t.shape}, {"data_offsets", {pos, pos + nbytes}}};
    pos += nbytes;
  }
  std::string h = header.dump();
  while ((8 + h.size()) % 8 != 0) h.push_back(' ');  // align data, as the reference writer does
  std::vector<std::byte> out(8 + h.size() + pos);
  const uint64_t hl = h.size();
  std::memcpy(out.data(), &hl, 8);
  std::memcpy(out.data() + 8, h.data(), h.size());
  std::byte* d = out.data() + 8 + h.size();
  for (const TensorRef& t : tensors) {
    int64_t n = 1;
    for (int64_t s : t.shape) n *= s;
    const std::size_t nbytes = static_cast<std::size_t>(n) * DtypeSize(t.dtype);
    if (nbytes) std::memcpy(d, t.data, nbytes);
    d += nbytes;
  }
  return out;
}

void Write(const std::string& path, const std::vector<TensorRef>& tensors,
           const std::map<std::string, std::string>& metadata) {
  const std::vector<std::byte> bytes = Serialize(tensors, metadata);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  SRMT_CHECK(fd >= 0, "cannot create '{}': {}", tmp, std::strerror(errno));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      SRMT_CHECK(false, "cannot write '{}': {}", tmp, std::strerror(err));
    }
    done += static_cast<std::size_t>(w);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    SRMT_CHECK(false, "cannot move '{}' into place as '{}': {}", tmp, path, std::strerror(err));
  }
}

}  // namespace srmt::safetensors
