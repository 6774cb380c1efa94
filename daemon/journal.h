// The measurement journal of cplslamd (--journal DIR): an append-only file
// DIR/measurements.journal holding every accepted measurement, so a restarted
// daemon rebuilds the same graph.
//
// File format (all integers little-endian):
//   header  8 bytes  "CPLSJRN1"
//   record  u32 length L (1 <= L <= kMaxPayload)
//           u32 CRC-32 (IEEE 802.3, reflected, as zlib/PNG) of the 4 length
//               bytes followed by the L payload bytes
//           L payload bytes (cplslamd stores one LCM-encoded
//               pose_measurement_t or landmark_measurement_t; the format
//               itself does not care)
//
// A crash can only tear the end of an append-only file. On open, the records
// are checked in order; the first bad one (incomplete, length out of range,
// CRC mismatch) starts the torn tail if it is the last thing in the file (its
// length reaches or passes the end of the file, or only zero bytes follow):
// the file is truncated to the last good record and a warning is returned.
// A bad record followed by more data is corruption, not a torn write, and is
// an error (nothing is truncated then: the operator decides).
//
// Durability: append() only writes (one write(2) per call); sync() makes
// everything appended so far durable with fdatasync(2). cplslamd appends and
// syncs once per update batch, before the solve whose map includes it.
//
// Compaction (compact(), journal_compaction.cpp): the journal is rewritten to
// a given record set through DIR/measurements.journal.compact (written,
// locked, fsynced), renamed over the journal, then DIR is fsynced. rename(2)
// is atomic, so a crash at any point leaves either the old or the new journal
// whole under its name; a leftover temp file is removed on the next open.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace cplslam::daemon {

// CRC-32 (polynomial 0xEDB88320 reflected, initial and final XOR 0xFFFFFFFF).
// `crc` continues a previous value: crc32(b, crc32(a)) == crc32(a + b).
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

class JournalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr char kJournalMagic[8] = {'C', 'P', 'L', 'S', 'J', 'R', 'N', '1'};
inline constexpr std::size_t kJournalHeaderSize = 8;
inline constexpr std::size_t kRecordHeaderSize = 8;
inline constexpr std::uint32_t kMaxPayload = 1u << 20;
inline constexpr char kJournalFileName[] = "measurements.journal";
inline constexpr char kCompactionTempName[] = "measurements.journal.compact";

// Encodes one record (header + payload). Throws JournalError if the payload
// is empty or larger than kMaxPayload.
std::string encode_record(const void* payload, std::size_t size);

// Result of checking journal bytes (the file's contents).
struct JournalScan {
  std::vector<std::string> payloads;  // good records, in order
  std::size_t good_size = 0;          // bytes up to the end of the last good record
  bool torn = false;                  // bytes after good_size are a torn tail
  std::string warning;                // set when torn: what was found and where
};

// Checks `bytes` (header included; empty bytes are an empty journal). Throws
// JournalError naming `name`, the record number and the offset on a bad
// header or on corruption before the end.
JournalScan scan_journal(const std::string& bytes, const std::string& name);

class Journal {
 public:
  // Opens (creating DIR and the file if needed) DIR/measurements.journal,
  // takes an exclusive flock(2) on it (a second open fails while it is held),
  // removes a temp file left by an interrupted compaction (see
  // leftover_note()), reads every good record, truncates a torn tail (see
  // warning()), and makes the file ready for appending. Throws JournalError
  // with a clear message.
  explicit Journal(const std::string& dir);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  const std::string& path() const { return path_; }
  // Records found on open, in order (cleared by release_recovered()).
  const std::vector<std::string>& recovered() const { return recovered_; }
  void release_recovered() { recovered_ = {}; }
  // Non-empty if a torn tail was truncated on open.
  const std::string& warning() const { return warning_; }

  // Appends records (one write). Throws JournalError on an I/O error.
  void append(const std::vector<std::string>& payloads);
  // fdatasync. Throws JournalError on an I/O error.
  void sync();

  // Replaces the whole journal by `payloads` (in order), atomically (see the
  // top of this file); afterwards appends go to the new file, still locked.
  // Throws JournalError if the new journal could not be made durable; the
  // old one is then still in place and in use, unchanged. (If only the final
  // directory fsync fails, the new journal is already in use; a power loss
  // may then bring back the old name's old contents, which are whole too.)
  void compact(const std::vector<std::string>& payloads);
  // Non-empty if open removed a leftover compaction temp file.
  const std::string& leftover_note() const { return leftover_note_; }

  std::int64_t records() const { return records_; }

 private:
  std::string dir_;
  std::string path_;
  int fd_ = -1;
  std::vector<std::string> recovered_;
  std::string warning_;
  std::string leftover_note_;
  std::int64_t records_ = 0;
};

}  // namespace cplslam::daemon
