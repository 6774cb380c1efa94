#include "daemon/journal.h"

#include "daemon/journal_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

namespace cplslam::daemon {
namespace {

using journal_file::errno_text;
using journal_file::sync_dir;
using journal_file::write_all;

std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    table[n] = c;
  }
  return table;
}

void put_u32(char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}

std::uint32_t get_u32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

bool all_zero(const std::string& bytes, std::size_t from) {
  for (std::size_t i = from; i < bytes.size(); ++i) {
    if (bytes[i] != 0) return false;
  }
  return true;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = make_crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string encode_record(const void* payload, std::size_t size) {
  if (size == 0) throw JournalError("journal record payload must not be empty");
  if (size > kMaxPayload) {
    throw JournalError("journal record payload of " + std::to_string(size) +
                       " bytes exceeds the maximum of " + std::to_string(kMaxPayload));
  }
  std::string rec(kRecordHeaderSize + size, '\0');
  put_u32(&rec[0], static_cast<std::uint32_t>(size));
  std::memcpy(&rec[kRecordHeaderSize], payload, size);
  const std::uint32_t crc = crc32(&rec[kRecordHeaderSize], size, crc32(&rec[0], 4));
  put_u32(&rec[4], crc);
  return rec;
}

JournalScan scan_journal(const std::string& bytes, const std::string& name) {
  JournalScan scan;
  if (bytes.empty()) return scan;
  if (bytes.size() < kJournalHeaderSize) {
    if (std::memcmp(bytes.data(), kJournalMagic, bytes.size()) == 0) {
      scan.torn = true;
      scan.warning = "journal " + name + ": torn header (" + std::to_string(bytes.size()) +
                     " of 8 bytes); starting an empty journal";
      return scan;
    }
    throw JournalError("journal " + name + ": not a cplslamd journal (bad header)");
  }
  if (std::memcmp(bytes.data(), kJournalMagic, kJournalHeaderSize) != 0) {
    throw JournalError("journal " + name + ": not a cplslamd journal (bad header)");
  }
  std::size_t pos = kJournalHeaderSize;
  scan.good_size = pos;
  std::size_t index = 0;  // 0-based record number
  while (pos < bytes.size()) {
    const std::size_t left = bytes.size() - pos;
    std::string problem;
    bool reaches_end = false;
    std::uint32_t length = 0;
    if (left < kRecordHeaderSize) {
      problem = "incomplete record header (" + std::to_string(left) + " of 8 bytes)";
      reaches_end = true;
    } else {
      length = get_u32(bytes.data() + pos);
      const std::uint32_t stored = get_u32(bytes.data() + pos + 4);
      if (length == 0 || length > kMaxPayload) {
        problem = "record length " + std::to_string(length) + " out of range";
      } else if (left - kRecordHeaderSize < length) {
        problem = "incomplete record (" + std::to_string(left - kRecordHeaderSize) + " of " +
                  std::to_string(length) + " payload bytes)";
        reaches_end = true;
      } else {
        const char* payload = bytes.data() + pos + kRecordHeaderSize;
        const std::uint32_t crc = crc32(payload, length, crc32(bytes.data() + pos, 4));
        if (crc != stored) {
          problem = "CRC mismatch";
          reaches_end = left - kRecordHeaderSize == length;
        } else {
          scan.payloads.emplace_back(payload, length);
          pos += kRecordHeaderSize + length;
          scan.good_size = pos;
          ++index;
          continue;
        }
      }
    }
    const std::string where = "journal " + name + ": record " + std::to_string(index + 1) +
                              " at offset " + std::to_string(pos) + ": " + problem;
    if (reaches_end || all_zero(bytes, pos)) {
      scan.torn = true;
      scan.warning = where + "; torn tail of " + std::to_string(left) +
                     " bytes truncated (" + std::to_string(index) + " good records kept)";
      return scan;
    }
    throw JournalError(where + ", followed by more data: corrupt journal (not a torn tail; "
                       "nothing was truncated)");
  }
  return scan;
}

Journal::Journal(const std::string& dir) : dir_(dir), path_(dir + "/" + kJournalFileName) {
  if (dir.empty()) throw JournalError("--journal: missing directory");
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    if (::mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST) {
      throw JournalError("journal directory " + dir + ": cannot create: " + errno_text());
    }
  } else if (!S_ISDIR(st.st_mode)) {
    throw JournalError("journal directory " + dir + ": not a directory");
  }
  const bool existed = ::access(path_.c_str(), F_OK) == 0;
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) throw JournalError("journal " + path_ + ": cannot open: " + errno_text());
  try {
    struct stat fst {};
    if (::fstat(fd_, &fst) != 0 || !S_ISREG(fst.st_mode)) {
      throw JournalError("journal " + path_ + ": not a regular file");
    }
    // One writer per journal: a second daemon on the same file would
    // interleave records.
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      throw JournalError("journal " + path_ + ": " +
                         (errno == EWOULDBLOCK ? std::string("in use by another process (locked)")
                                               : "cannot lock: " + errno_text()));
    }
    // Only the lock holder may touch the compaction temp file: a leftover
    // one is an interrupted compaction, whose journal is still the old one.
    const std::string temp = dir_ + "/" + kCompactionTempName;
    if (::unlink(temp.c_str()) == 0) {
      leftover_note_ = "removed " + temp + " left by an interrupted compaction; " + path_ +
                       " itself is intact";
    } else if (errno != ENOENT) {
      throw JournalError("journal " + temp + ": cannot remove a leftover compaction file: " +
                         errno_text());
    }
    std::string bytes;
    char buf[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw JournalError("journal " + path_ + ": read failed: " + errno_text());
      }
      if (n == 0) break;
      bytes.append(buf, static_cast<std::size_t>(n));
    }
    JournalScan scan = scan_journal(bytes, path_);
    if (scan.torn || bytes.size() < kJournalHeaderSize) {
      // Cut the torn tail (or a torn / missing header) and make it durable
      // before anything new is appended after it.
      const std::size_t keep = scan.good_size;
      if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0) {
        throw JournalError("journal " + path_ + ": cannot truncate torn tail: " + errno_text());
      }
      if (keep == 0) {
        if (::lseek(fd_, 0, SEEK_SET) < 0) {
          throw JournalError("journal " + path_ + ": seek failed: " + errno_text());
        }
        write_all(fd_, std::string(kJournalMagic, kJournalHeaderSize), path_);
      }
      if (::fdatasync(fd_) != 0) {
        throw JournalError("journal " + path_ + ": fdatasync failed: " + errno_text());
      }
    }
    if (!existed) sync_dir(dir);
    if (::lseek(fd_, 0, SEEK_END) < 0) {
      throw JournalError("journal " + path_ + ": seek failed: " + errno_text());
    }
    recovered_ = std::move(scan.payloads);
    records_ = static_cast<std::int64_t>(recovered_.size());
    warning_ = std::move(scan.warning);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

Journal::~Journal() {
  if (fd_ >= 0) ::close(fd_);
}

void Journal::append(const std::vector<std::string>& payloads) {
  if (payloads.empty()) return;
  std::string data;
  std::size_t total = 0;
  for (const std::string& p : payloads) total += kRecordHeaderSize + p.size();
  data.reserve(total);
  for (const std::string& p : payloads) data += encode_record(p.data(), p.size());
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  try {
    write_all(fd_, data, path_);
  } catch (const JournalError&) {
    // Do not leave half a record for later appends to follow.
    if (before >= 0 && ::ftruncate(fd_, before) == 0) ::lseek(fd_, before, SEEK_SET);
    throw;
  }
  records_ += static_cast<std::int64_t>(payloads.size());
}

void Journal::sync() {
  if (::fdatasync(fd_) != 0) {
    throw JournalError("journal " + path_ + ": fdatasync failed: " + errno_text());
  }
}

}  // namespace cplslam::daemon
