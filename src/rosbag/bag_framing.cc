#include "bag_framing.h"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

namespace reflo::rosbag_input::internal {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicSize = sizeof(kMagic) - 1;
// Record headers hold a few fields, a connection's data (its message
// definition) a few tens of kB, a chunk 768 kB by default. Larger is damage,
// and is not read into memory.
constexpr uint32_t kMaxHeaderBytes = 1u << 24;
constexpr uint32_t kMaxChunkBytes = 1u << 28;
constexpr int kOpMessageData = 0x02;
constexpr int kOpIndexData = 0x04;
constexpr int kOpFileHeader = 0x03;
constexpr int kOpChunk = 0x05;
constexpr int kOpChunkInfo = 0x06;
constexpr int kOpConnection = 0x07;

uint32_t LittleEndian32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 | static_cast<uint32_t>(p[2]) << 16 |
         static_cast<uint32_t>(p[3]) << 24;
}

Status Bad(uint64_t offset, const std::string& what) {
  return Status::InvalidInput("byte " + std::to_string(offset) + ": " + what);
}

// The name=value fields of a record header (or of a connection's data): each
// a 4-byte length, then that many bytes holding an '='.
Status CheckFields(const uint8_t* p, uint32_t size, uint64_t offset) {
  for (uint32_t at = 0; at < size;) {
    if (size - at < 4) return Bad(offset + at, "header field length cut off");
    const uint32_t len = LittleEndian32(p + at);
    at += 4;
    if (len > size - at) {
      return Bad(offset + at - 4, "header field of " + std::to_string(len) + " bytes in the " +
                                      std::to_string(size - at) + " left of its header");
    }
    if (std::memchr(p + at, '=', len) == nullptr) return Bad(offset + at, "header field without '='");
    at += len;
  }
  return Status::Ok();
}

// The value of header field `name` (fields checked), or nullptr; *len its size.
const uint8_t* Field(const std::vector<uint8_t>& h, const char* name, uint32_t* len) {
  const size_t n = std::strlen(name);
  for (uint32_t at = 0; at + 4 <= h.size();) {
    const uint32_t l = LittleEndian32(h.data() + at);
    at += 4;
    if (l > n && std::memcmp(h.data() + at, name, n) == 0 && h[at + n] == '=') {
      *len = l - static_cast<uint32_t>(n) - 1;
      return h.data() + at + n + 1;
    }
    at += l;
  }
  return nullptr;
}

// A little-endian integer field of `bytes` bytes (op 1, counts 4, positions 8), or -1.
int64_t Number(const std::vector<uint8_t>& h, const char* name, uint32_t bytes) {
  uint32_t len = 0;
  const uint8_t* v = Field(h, name, &len);
  if (v == nullptr || len != bytes) return -1;
  uint64_t x = 0;
  for (int i = static_cast<int>(bytes) - 1; i >= 0; --i) x = x << 8 | v[i];
  return x > static_cast<uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<int64_t>(x);
}

// One record as rosbag_storage reads it: header length, fields, data length.
struct Record {
  uint64_t at = 0;
  int op = -1;
  std::vector<uint8_t> header;
  uint64_t data_at = 0;  // first byte of the data
  uint32_t data_len = 0;
};

// A byte source: the file, or a chunk's uncompressed data in memory.
class Source {
 public:
  virtual ~Source() = default;
  virtual bool Read(uint64_t offset, uint32_t n, uint8_t* out) = 0;
};

class FileSource : public Source {
 public:
  explicit FileSource(FILE* f) : f_(f) {}
  bool Read(uint64_t offset, uint32_t n, uint8_t* out) override {
    return fseeko(f_, static_cast<off_t>(offset), SEEK_SET) == 0 && std::fread(out, 1, n, f_) == n;
  }

 private:
  FILE* f_;
};

class MemorySource : public Source {
 public:
  MemorySource(const uint8_t* p, size_t size) : p_(p), size_(size) {}
  bool Read(uint64_t offset, uint32_t n, uint8_t* out) override {
    if (offset > size_ || n > size_ - offset) return false;
    if (n > 0) std::memcpy(out, p_ + offset, n);  // an empty record's data has no buffer
    return true;
  }

 private:
  const uint8_t* p_;
  size_t size_;
};

Status ReadRecord(Source* src, uint64_t at, uint64_t end, Record* r) {
  uint8_t len4[4];
  r->at = at;
  if (end - at < 4 || !src->Read(at, 4, len4)) return Bad(at, "record cut off");
  const uint32_t header_len = LittleEndian32(len4);
  if (header_len > kMaxHeaderBytes || header_len > end - at - 4) {
    return Bad(at, "record header of " + std::to_string(header_len) + " bytes does not fit");
  }
  r->header.resize(header_len);
  if (!src->Read(at + 4, header_len, r->header.data())) return Bad(at, "record cut off");
  if (Status s = CheckFields(r->header.data(), header_len, at + 4); !s.ok()) return s;
  r->op = static_cast<int>(Number(r->header, "op", 1));
  r->data_at = at + 4 + header_len + 4;
  if (end - (r->data_at - 4) < 4 || !src->Read(r->data_at - 4, 4, len4)) return Bad(r->data_at - 4, "data length cut off");
  r->data_len = LittleEndian32(len4);
  if (r->data_len > end - r->data_at) {
    return Bad(r->data_at - 4, "record data of " + std::to_string(r->data_len) + " bytes does not fit");
  }
  return Status::Ok();
}

// A connection record's data is a header too (topic, type, definition).
Status CheckConnection(Source* src, const Record& r) {
  if (r.data_len > kMaxHeaderBytes) return Bad(r.at, "connection record too large");
  std::vector<uint8_t> data(r.data_len);
  if (!src->Read(r.data_at, r.data_len, data.data())) return Bad(r.at, "record cut off");
  return CheckFields(data.data(), r.data_len, r.data_at);
}

// The chunk's records, uncompressed; *messages: where each message record
// begins in it.
Status CheckChunk(Source* file, const Record& chunk, std::vector<uint32_t>* messages) {
  uint32_t len = 0;
  const uint8_t* c = Field(chunk.header, "compression", &len);
  const std::string compression = c != nullptr ? std::string(reinterpret_cast<const char*>(c), len) : "";
  const int64_t size = Number(chunk.header, "size", 4);
  if (size < 0 || size > kMaxChunkBytes || chunk.data_len > kMaxChunkBytes) {
    return Bad(chunk.at, "chunk size missing or too large");
  }
  // Not value-initialised: a damaged size costs address space, not memory, until decompression fails.
  std::unique_ptr<uint8_t[]> raw(new uint8_t[chunk.data_len + 1]);
  if (!file->Read(chunk.data_at, chunk.data_len, raw.get())) return Bad(chunk.at, "record cut off");
  std::unique_ptr<uint8_t[]> decompressed;
  const uint8_t* data = raw.get();
  unsigned int out = static_cast<unsigned int>(size);
  if (compression == "none") {
    out = chunk.data_len;
  } else if (compression == "bz2" || compression == "lz4") {
    decompressed.reset(new uint8_t[static_cast<size_t>(size) + 1]);
    char* dst = reinterpret_cast<char*>(decompressed.get());
    char* src = reinterpret_cast<char*>(raw.get());
    const bool ok = compression == "bz2" ? BZ2_bzBuffToBuffDecompress(dst, &out, src, chunk.data_len, 0, 0) == BZ_OK
                                         : roslz4_buffToBuffDecompress(src, chunk.data_len, dst, &out) == ROSLZ4_OK;
    if (!ok) return Bad(chunk.data_at, compression + " chunk does not decompress");
    data = decompressed.get();
  } else {
    return Bad(chunk.at, "unknown chunk compression '" + compression + "'");
  }
  if (out != static_cast<unsigned int>(size)) return Bad(chunk.at, "chunk is not the size its header says");
  MemorySource mem(data, out);
  messages->clear();
  for (uint64_t at = 0; at < out;) {
    Record r;
    if (Status s = ReadRecord(&mem, at, out, &r); !s.ok()) {
      return Bad(chunk.data_at, "in the chunk: " + s.message());
    }
    if (r.op == kOpConnection) {
      if (Status s = CheckConnection(&mem, r); !s.ok()) return Bad(chunk.data_at, "in the chunk: " + s.message());
    }
    if (r.op == kOpMessageData) messages->push_back(static_cast<uint32_t>(at));
    at = r.data_at + r.data_len;
  }
  return Status::Ok();
}

// rosbag_storage reads an index data or chunk info record's `count` entries,
// not its data length, and then the next record from where it stopped: data
// longer than the entries would make it take a header length from inside
// this record (a 2.3 GB allocation, found by fuzz_bag).
Status CheckEntries(const Record& r, const char* what, uint32_t entry_bytes) {
  const int64_t count = Number(r.header, "count", 4);
  if (count < 0) return Bad(r.at, std::string(what) + " without a 4-byte count");
  if (static_cast<uint64_t>(count) * entry_bytes != r.data_len) {
    return Bad(r.at, std::string(what) + " of " + std::to_string(r.data_len) + " bytes is not its count (" +
                         std::to_string(count) + ") of " + std::to_string(entry_bytes) + "-byte entries");
  }
  return Status::Ok();
}

// An index data record lists (time, offset) per message of the chunk before it.
// rosbag_storage reads a message at each offset; at a connection record it
// would skip the header but not the data, and read the data as a record.
Status CheckIndexData(Source* file, const Record& r, const std::vector<uint32_t>& chunk_messages) {
  if (Status s = CheckEntries(r, "index data", 12); !s.ok()) return s;
  const int64_t count = Number(r.header, "count", 4);
  std::vector<uint8_t> data(static_cast<size_t>(count) * 12);
  if (!file->Read(r.data_at, static_cast<uint32_t>(data.size()), data.data())) return Bad(r.at, "record cut off");
  for (int64_t k = 0; k < count; ++k) {
    const uint32_t offset = LittleEndian32(data.data() + 12 * k + 8);
    if (!std::binary_search(chunk_messages.begin(), chunk_messages.end(), offset)) {
      return Bad(r.data_at + 12 * k, "message offset " + std::to_string(offset) + " is not a message of its chunk");
    }
  }
  return Status::Ok();
}

}  // namespace

Status CheckBagFraming(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (file == nullptr) return Status::NotFound(path + ": cannot open: " + std::strerror(errno));
  char magic[kMagicSize];
  if (std::fread(magic, 1, kMagicSize, file.get()) != kMagicSize || std::memcmp(magic, kMagic, kMagicSize) != 0) {
    // rosbag_storage would also try format 1.2 (before 2010), and read a damaged first line as some version.
    return Status::InvalidInput("the file does not begin with \"#ROSBAG V2.0\" (ROS 1 bag format 2.0)");
  }
  if (std::fseek(file.get(), 0, SEEK_END) != 0) return Status::IoError(path + ": cannot seek");
  const off_t end = ftello(file.get());
  if (end < 0) return Status::IoError(path + ": cannot seek");
  FileSource src(file.get());

  // Every top-level record, and what the positions in them point to.
  std::vector<uint64_t> starts;
  std::vector<int> ops;
  std::vector<std::pair<uint64_t, int64_t>> seeks;  // (record, position it names)
  int64_t index_pos = -1, conn_count = 0, chunk_count = 0;
  std::vector<uint32_t> chunk_messages;  // message records of the last chunk
  for (uint64_t at = kMagicSize; at < static_cast<uint64_t>(end);) {
    Record r;
    if (Status s = ReadRecord(&src, at, static_cast<uint64_t>(end), &r); !s.ok()) return s;
    Status s;
    switch (r.op) {
      case kOpFileHeader:
        index_pos = Number(r.header, "index_pos", 8);
        conn_count = Number(r.header, "conn_count", 4);
        chunk_count = Number(r.header, "chunk_count", 4);
        // index_pos 0: unindexed, which rosbag_storage reports itself. Any other 0 is byte 0.
        if (index_pos != 0) seeks.emplace_back(at, index_pos);
        break;
      case kOpChunk:
        s = CheckChunk(&src, r, &chunk_messages);
        break;
      case kOpIndexData:
        s = CheckIndexData(&src, r, chunk_messages);
        break;
      case kOpChunkInfo:
        s = CheckEntries(r, "chunk info", 8);  // (connection, message count) pairs
        seeks.emplace_back(at, Number(r.header, "chunk_pos", 8));
        break;
      case kOpConnection:
        s = CheckConnection(&src, r);
        break;
      default:
        break;
    }
    if (!s.ok()) return s;
    starts.push_back(at);
    ops.push_back(r.op);
    at = r.data_at + r.data_len;
  }
  // rosbag_storage seeks to these: each must be where a record starts.
  for (const auto& [record, position] : seeks) {
    if (position < 0 || !std::binary_search(starts.begin(), starts.end(), static_cast<uint64_t>(position))) {
      return Bad(record, "points to byte " + std::to_string(position) + ", where no record starts");
    }
  }
  // From the index it reads conn_count connection records, then chunk_count chunk infos, in a row.
  if (index_pos > 0) {
    size_t i = std::lower_bound(starts.begin(), starts.end(), static_cast<uint64_t>(index_pos)) - starts.begin();
    auto run = [&](int64_t count, int op) {
      for (int64_t k = 0; k < count; ++k, ++i) {
        if (i >= ops.size() || ops[i] != op) return false;
      }
      return true;
    };
    if (conn_count < 0 || chunk_count < 0 || !run(conn_count, kOpConnection) || !run(chunk_count, kOpChunkInfo)) {
      return Bad(static_cast<uint64_t>(index_pos), "the index holds fewer connections or chunks than the file header counts");
    }
  }
  return Status::Ok();
}

}  // namespace reflo::rosbag_input::internal
