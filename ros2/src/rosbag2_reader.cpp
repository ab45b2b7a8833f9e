#include "rosbag2_reader.h"

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>

#ifdef ARTVS_MCAP_LZ4
#include <lz4frame.h>
#endif
#ifdef ARTVS_MCAP_ZSTD
#include <zstd.h>
#endif

#include "artvs/core/error.h"

namespace artvs::ros2 {
namespace {

constexpr uint8_t kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr char kSqliteMagic[16] = "SQLite format 3";  // with its terminating zero: the file's first 16 bytes
constexpr uint64_t kMaxChunk = uint64_t{1} << 32;     // 4 GiB: no recorder writes a bigger chunk

void sortByLogTime(std::vector<BagMessage>& messages) {
  std::stable_sort(messages.begin(), messages.end(),
                   [](const BagMessage& a, const BagMessage& b) { return a.log_time_ns < b.log_time_ns; });
}

// ---- sqlite3 ----------------------------------------------------------------------------------------------

std::string text(sqlite3_stmt* s, int column) {
  const unsigned char* t = sqlite3_column_text(s, column);
  return t ? reinterpret_cast<const char*>(t) : "";
}

// ---- MCAP -------------------------------------------------------------------------------------------------

uint32_t crc32(const uint8_t* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Bounds-checked little-endian reads over [p, end); every failure names the file, the field and its offset.
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t size, const std::string& what, size_t base)
      : begin_(p), p_(p), end_(p + size), what_(what), base_(base) {}
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  size_t offset() const { return base_ + static_cast<size_t>(p_ - begin_); }
  bool atEnd() const { return p_ == end_; }
  [[noreturn]] void fail(const std::string& problem) const {
    throw Error(what_ + ": " + problem + " at byte " + std::to_string(offset()));
  }
  const uint8_t* bytes(uint64_t n, const char* field) {
    if (n > left())
      fail(std::string("truncated ") + field + " (" + std::to_string(n) + " bytes, " + std::to_string(left()) +
           " left)");
    const uint8_t* at = p_;
    p_ += n;
    return at;
  }
  template <typename T>
  T le(const char* field) {
    const uint8_t* b = bytes(sizeof(T), field);
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(b[i]) << (8 * i));
    return v;
  }
  std::string str(const char* field) {
    const uint32_t n = le<uint32_t>(field);
    const uint8_t* b = bytes(n, field);
    return {reinterpret_cast<const char*>(b), n};
  }
  Cursor sub(uint64_t n, const char* field) {
    const size_t at = offset();
    const uint8_t* b = bytes(n, field);
    return {b, static_cast<size_t>(n), what_, at};
  }

 private:
  const uint8_t* begin_;
  const uint8_t* p_;
  const uint8_t* end_;
  const std::string& what_;
  size_t base_;
};

struct Channel {
  std::string topic, encoding;
  uint16_t schema = 0;
};

class McapParser {
 public:
  explicit McapParser(const std::string& what) : what_(what) {}

  std::vector<BagMessage> parse(const uint8_t* data, size_t size) {
    // Leading magic, Header, ..., Data End, [summary], Footer, trailing magic.
    if (size < 8 || std::memcmp(data, kMcapMagic, 8) != 0) throw Error(what_ + ": not an MCAP file (no magic)");
    if (size < 8 + 9 + 9 + 20 + 8 || std::memcmp(data + size - 8, kMcapMagic, 8) != 0)
      throw Error(what_ + ": truncated MCAP file (no closing magic: the recording did not finish)");
    if (data[size - 8 - 29] != 0x02) throw Error(what_ + ": corrupt MCAP file (no Footer before the closing magic)");
    Cursor c(data + 8, size - 16, what_, 8);
    bool header = false;
    for (;;) {
      if (c.atEnd()) throw Error(what_ + ": corrupt MCAP file (no Data End record)");
      const uint8_t op = c.le<uint8_t>("record opcode");
      const uint64_t length = c.le<uint64_t>("record length");
      Cursor r = c.sub(length, "record");
      if (!header && op != 0x01)
        r.fail("MCAP file does not start with a Header record (opcode " + std::to_string(op) + ")");
      if (op == 0x01) {
        header = true;
      } else if (op == 0x0F) {  // Data End: the summary section (indexes, statistics) is not needed
        break;
      } else if (op == 0x02) {
        r.fail("Footer record before Data End");
      } else if (op == 0x06) {
        chunk(r);
      } else {
        record(op, r);
      }
    }
    sortByLogTime(messages_);
    return std::move(messages_);
  }

 private:
  // Schema, Channel and Message (in and out of chunks); every other record (indexes, attachments, metadata, ...)
  // is skipped.
  void record(uint8_t op, Cursor& r) {
    if (op == 0x03) {
      const uint16_t id = r.le<uint16_t>("schema id");
      if (id == 0) r.fail("schema id 0 (reserved)");
      schemas_[id] = r.str("schema name");
    } else if (op == 0x04) {
      const uint16_t id = r.le<uint16_t>("channel id");
      Channel ch;
      ch.schema = r.le<uint16_t>("channel schema id");
      ch.topic = r.str("channel topic");
      ch.encoding = r.str("channel message encoding");
      if (ch.schema != 0 && !schemas_.count(ch.schema))
        r.fail("channel " + std::to_string(id) + " names schema " + std::to_string(ch.schema) +
               ", which no earlier Schema record defines");
      channels_[id] = std::move(ch);
    } else if (op == 0x05) {
      const uint16_t id = r.le<uint16_t>("message channel id");
      r.le<uint32_t>("message sequence");
      const uint64_t log_time = r.le<uint64_t>("message log time");
      r.le<uint64_t>("message publish time");
      const auto ch = channels_.find(id);
      if (ch == channels_.end())
        r.fail("message on channel " + std::to_string(id) + ", which no earlier Channel record defines");
      if (log_time > static_cast<uint64_t>(INT64_MAX)) r.fail("message log time beyond 2262");
      BagMessage m;
      m.topic = ch->second.topic;
      m.type = ch->second.schema ? schemas_[ch->second.schema] : "";
      m.encoding = ch->second.encoding;
      m.log_time_ns = static_cast<int64_t>(log_time);
      const size_t n = r.left();
      const uint8_t* b = r.bytes(n, "message data");
      m.data.assign(b, b + n);
      messages_.push_back(std::move(m));
    }
  }

  void chunk(Cursor& r) {
    r.le<uint64_t>("chunk message start time");
    r.le<uint64_t>("chunk message end time");
    const uint64_t size = r.le<uint64_t>("chunk uncompressed size");
    const uint32_t crc = r.le<uint32_t>("chunk uncompressed crc");
    const std::string compression = r.str("chunk compression");
    const uint64_t length = r.le<uint64_t>("chunk records length");
    const size_t at = r.offset();
    const uint8_t* records = r.bytes(length, "chunk records");
    if (size > kMaxChunk) r.fail("chunk of " + std::to_string(size) + " bytes uncompressed (over 4 GiB)");
    std::vector<uint8_t> plain;
    const uint8_t* p = records;
    if (compression.empty()) {
      if (size != length)
        r.fail("uncompressed chunk of " + std::to_string(length) + " bytes says it holds " + std::to_string(size));
    } else {
      plain = decompress(compression, records, static_cast<size_t>(length), static_cast<size_t>(size), r);
      p = plain.data();
    }
    if (crc != 0 && crc32(p, static_cast<size_t>(size)) != crc) r.fail("chunk CRC mismatch (corrupt chunk)");
    const std::string inner = what_ + " (chunk at byte " + std::to_string(at) + ")";
    Cursor c(p, static_cast<size_t>(size), inner, 0);
    while (!c.atEnd()) {
      const uint8_t op = c.le<uint8_t>("record opcode");
      const uint64_t n = c.le<uint64_t>("record length");
      Cursor rec = c.sub(n, "record");
      if (op == 0x06 || op == 0x01 || op == 0x02 || op == 0x0F)
        rec.fail("record opcode " + std::to_string(op) + " inside a chunk");
      record(op, rec);
    }
  }

  std::vector<uint8_t> decompress(const std::string& compression, const uint8_t* in, size_t in_size, size_t size,
                                  const Cursor& r) {
    // Streaming, so that the output grows with what the data really holds, never by what the chunk claims; one byte
    // of room beyond `size` tells a chunk that holds more than it says.
    std::vector<uint8_t> out(std::min(size + 1, std::max<size_t>(in_size * 4, 1 << 16)));
    size_t used = 0;
    const auto room = [&] {
      if (used < out.size()) return;
      if (out.size() > size) r.fail(compression + " chunk holds more than its " + std::to_string(size) + " bytes");
      out.resize(std::min(size + 1, out.size() * 2));
    };
    const auto finish = [&](bool complete) {
      if (!complete) r.fail("truncated " + compression + " chunk");
      if (used != size)
        r.fail(compression + " chunk decompresses to " + std::to_string(used) + " bytes, not its " +
               std::to_string(size));
      out.resize(used);
      return out;
    };
#ifdef ARTVS_MCAP_ZSTD
    if (compression == "zstd") {
      std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> ctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
      if (!ctx) r.fail("out of memory for zstd");
      ZSTD_inBuffer src{in, in_size, 0};
      size_t ret = 1;
      for (;;) {
        room();
        ZSTD_outBuffer dst{out.data(), out.size(), used};
        const size_t before = src.pos;
        ret = ZSTD_decompressStream(ctx.get(), &dst, &src);
        if (ZSTD_isError(ret)) r.fail(std::string("corrupt zstd chunk: ") + ZSTD_getErrorName(ret));
        const bool progress = dst.pos > used || src.pos > before;
        used = dst.pos;
        if (used > size) r.fail("zstd chunk holds more than its " + std::to_string(size) + " bytes");
        if (ret == 0 && src.pos == in_size) break;
        if (!progress) break;
      }
      return finish(ret == 0 && src.pos == in_size);
      // cppcheck-suppress missingReturn ; the block ends in return (cppcheck 2.10 misreads it)
    }
#endif
#ifdef ARTVS_MCAP_LZ4
    if (compression == "lz4") {
      LZ4F_dctx* raw = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) r.fail("out of memory for lz4");
      std::unique_ptr<LZ4F_dctx, LZ4F_errorCode_t (*)(LZ4F_dctx*)> ctx(raw, LZ4F_freeDecompressionContext);
      size_t consumed = 0, hint = 1;
      for (;;) {
        room();
        size_t dst_size = out.size() - used, src_size = in_size - consumed;
        hint = LZ4F_decompress(ctx.get(), out.data() + used, &dst_size, in + consumed, &src_size, nullptr);
        if (LZ4F_isError(hint)) r.fail(std::string("corrupt lz4 chunk: ") + LZ4F_getErrorName(hint));
        used += dst_size;
        consumed += src_size;
        if (used > size) r.fail("lz4 chunk holds more than its " + std::to_string(size) + " bytes");
        if (hint == 0 && consumed == in_size) break;
        if (dst_size == 0 && src_size == 0) break;
      }
      return finish(hint == 0 && consumed == in_size);
      // cppcheck-suppress missingReturn ; the block ends in return (cppcheck 2.10 misreads it)
    }
#endif
    (void)in;
    (void)finish;
    r.fail("chunk compression '" + compression + "' is not supported by this build (supported: none" +
#ifdef ARTVS_MCAP_LZ4
           ", lz4" +
#endif
#ifdef ARTVS_MCAP_ZSTD
           ", zstd" +
#endif
           ")");
  }

  const std::string& what_;
  std::map<uint16_t, std::string> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<BagMessage> messages_;
};

std::vector<uint8_t> fileBytes(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read '" + path.string() + "'");
  std::vector<uint8_t> bytes{std::istreambuf_iterator<char>(f), {}};
  if (f.bad()) throw Error("cannot read '" + path.string() + "'");
  return bytes;
}

}  // namespace

std::vector<BagMessage> readDb3(const std::filesystem::path& path) {
  const std::string what = "rosbag2 sqlite3 file '" + path.string() + "'";
  if (!std::filesystem::is_regular_file(path)) throw Error(what + ": no such file");
  sqlite3* raw = nullptr;
  const int open = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  std::unique_ptr<sqlite3, int (*)(sqlite3*)> db(raw, sqlite3_close);
  const auto fail = [&](const std::string& doing) -> void {
    throw Error(what + ": " + doing + ": " + (db ? sqlite3_errmsg(db.get()) : "out of memory"));
  };
  if (open != SQLITE_OK) fail("cannot open");
  sqlite3_busy_timeout(db.get(), 2000);  // a recorder still writing it: wait a little, never forever
  const char* sql =
      "SELECT m.timestamp, t.name, t.type, t.serialization_format, m.data, m.topic_id FROM messages m "
      "LEFT JOIN topics t ON m.topic_id = t.id ORDER BY m.timestamp, m.id";
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db.get(), sql, -1, &st, nullptr) != SQLITE_OK)
    fail("not a rosbag2 recording (tables topics and messages)");
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(st, sqlite3_finalize);
  std::vector<BagMessage> messages;
  for (;;) {
    const int rc = sqlite3_step(st);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) fail("cannot read its messages");
    if (sqlite3_column_type(st, 1) == SQLITE_NULL)
      throw Error(what + ": a message names topic id " + std::to_string(sqlite3_column_int64(st, 5)) +
                  ", which the topics table does not hold");
    BagMessage m;
    m.log_time_ns = sqlite3_column_int64(st, 0);
    m.topic = text(st, 1);
    m.type = text(st, 2);
    m.encoding = text(st, 3);
    const auto* blob = static_cast<const uint8_t*>(sqlite3_column_blob(st, 4));
    const int n = sqlite3_column_bytes(st, 4);
    if (blob && n > 0) m.data.assign(blob, blob + n);
    messages.push_back(std::move(m));
  }
  sortByLogTime(messages);  // already in order; an integer column of other types sorts differently
  return messages;
}

std::vector<BagMessage> readMcap(const uint8_t* data, size_t size, const std::string& what) {
  return McapParser(what).parse(data, size);
}

std::vector<BagMessage> readMcapFile(const std::filesystem::path& path) {
  const std::vector<uint8_t> bytes = fileBytes(path);
  return readMcap(bytes.data(), bytes.size(), "MCAP file '" + path.string() + "'");
}

std::vector<BagMessage> readBag(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) {
    // A rosbag2 folder: metadata.yaml lists its files (relative_file_paths), else the one recording in it.
    std::vector<std::filesystem::path> files;
    const auto metadata = path / "metadata.yaml";
    if (std::filesystem::exists(metadata)) {
      try {
        const YAML::Node info = YAML::LoadFile(metadata.string())["rosbag2_bagfile_information"];
        if (!info || !info["relative_file_paths"] || !info["relative_file_paths"].IsSequence())
          throw Error("no rosbag2_bagfile_information.relative_file_paths");
        for (const auto& f : info["relative_file_paths"]) files.push_back(path / f.as<std::string>());
      } catch (const YAML::Exception& e) {
        throw Error("rosbag2 folder '" + path.string() + "': bad metadata.yaml: " + e.what());
      } catch (const Error& e) {
        throw Error("rosbag2 folder '" + path.string() + "': bad metadata.yaml: " + e.what());
      }
    } else {
      for (const auto& e : std::filesystem::directory_iterator(path))
        if (e.path().extension() == ".db3" || e.path().extension() == ".mcap") files.push_back(e.path());
      std::sort(files.begin(), files.end());
    }
    if (files.empty()) throw Error("rosbag2 folder '" + path.string() + "' holds no .db3 or .mcap recording");
    std::vector<BagMessage> all;
    for (const auto& f : files) {
      std::vector<BagMessage> part = readBag(f);
      all.insert(all.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
    }
    sortByLogTime(all);
    return all;
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read bag '" + path.string() + "'");
  char head[16] = {};
  f.read(head, sizeof head);
  f.close();
  if (std::memcmp(head, kMcapMagic, 8) == 0) return readMcapFile(path);
  if (std::memcmp(head, kSqliteMagic, 16) == 0) return readDb3(path);
  throw Error("bag '" + path.string() + "' is neither a rosbag2 sqlite3 (.db3) nor an MCAP (.mcap) file");
}

}  // namespace artvs::ros2
