// The journal's record format: CRC-32, record encoding, torn tails at every
// byte offset of the last record, corrupt CRCs, corruption before the end,
// and the file-level open/append/truncate cycle.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "daemon/journal.h"

namespace cplslam::daemon {
namespace {

std::string header() { return std::string(kJournalMagic, kJournalHeaderSize); }

std::string journal_of(const std::vector<std::string>& payloads) {
  std::string bytes = header();
  for (const std::string& p : payloads) bytes += encode_record(p.data(), p.size());
  return bytes;
}

std::vector<std::string> sample_payloads() {
  return {"first record", std::string(300, 'x'), std::string("\0\1\2\3 binary", 11), "last one"};
}

// A fresh, empty directory under the test's temporary directory.
std::string temp_dir(const std::string& name) {
  const char* base = std::getenv("TMPDIR");
  std::string dir = std::string(base ? base : "/tmp") + "/cplslam_journal_test_" +
                    std::to_string(::getpid()) + "_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

TEST(Crc32, KnownValues) {
  // The standard check value of CRC-32/ISO-HDLC.
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(crc32("", 0), 0u);
  EXPECT_EQ(crc32("The quick brown fox jumps over the lazy dog", 43), 0x414FA339u);
  // Continuation.
  EXPECT_EQ(crc32("56789", 5, crc32("1234", 4)), 0xCBF43926u);
}

TEST(JournalRecord, LayoutIsLengthCrcPayload) {
  const std::string rec = encode_record("abc", 3);
  ASSERT_EQ(rec.size(), 11u);
  EXPECT_EQ(rec.substr(0, 4), std::string("\3\0\0\0", 4));  // little-endian length
  const std::uint32_t crc = crc32("abc", 3, crc32(rec.data(), 4));
  const std::string crc_bytes{static_cast<char>(crc & 0xFF), static_cast<char>((crc >> 8) & 0xFF),
                              static_cast<char>((crc >> 16) & 0xFF),
                              static_cast<char>((crc >> 24) & 0xFF)};
  EXPECT_EQ(rec.substr(4, 4), crc_bytes);
  EXPECT_EQ(rec.substr(8), "abc");
  EXPECT_THROW(encode_record("", 0), JournalError);
  EXPECT_THROW(encode_record(std::string(kMaxPayload + 1, 'a').data(), kMaxPayload + 1),
               JournalError);
}

TEST(JournalScan, ReadsEveryGoodRecord) {
  const auto payloads = sample_payloads();
  const std::string bytes = journal_of(payloads);
  const JournalScan scan = scan_journal(bytes, "j");
  EXPECT_EQ(scan.payloads, payloads);
  EXPECT_FALSE(scan.torn);
  EXPECT_EQ(scan.good_size, bytes.size());
  EXPECT_TRUE(scan.warning.empty());
  EXPECT_TRUE(scan_journal("", "j").payloads.empty());
  EXPECT_TRUE(scan_journal(header(), "j").payloads.empty());
}

TEST(JournalScan, TornTailAtEveryByteOfTheLastRecord) {
  const auto payloads = sample_payloads();
  const std::string full = journal_of(payloads);
  const std::string before_last =
      journal_of(std::vector<std::string>(payloads.begin(), payloads.end() - 1));
  for (std::size_t cut = before_last.size() + 1; cut < full.size(); ++cut) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    const JournalScan scan = scan_journal(full.substr(0, cut), "j");
    EXPECT_TRUE(scan.torn);
    EXPECT_EQ(scan.good_size, before_last.size());
    ASSERT_EQ(scan.payloads.size(), payloads.size() - 1);
    EXPECT_EQ(scan.payloads.back(), payloads[payloads.size() - 2]);
    EXPECT_NE(scan.warning.find("journal j: record 4 at offset " +
                                std::to_string(before_last.size()) + ": incomplete record"),
              std::string::npos)
        << scan.warning;
    EXPECT_NE(scan.warning.find("torn tail of " + std::to_string(cut - before_last.size()) +
                                " bytes truncated (3 good records kept)"),
              std::string::npos)
        << scan.warning;
  }
}

TEST(JournalScan, TornHeader) {
  for (std::size_t cut = 1; cut < kJournalHeaderSize; ++cut) {
    const JournalScan scan = scan_journal(header().substr(0, cut), "j");
    EXPECT_TRUE(scan.torn);
    EXPECT_EQ(scan.good_size, 0u);
    EXPECT_NE(scan.warning.find("torn header"), std::string::npos);
  }
  EXPECT_THROW(scan_journal("XPLS", "j"), JournalError);
  try {
    scan_journal("not a journal at all", "j");
    FAIL() << "no error";
  } catch (const JournalError& e) {
    EXPECT_STREQ(e.what(), "journal j: not a cplslamd journal (bad header)");
  }
}

TEST(JournalScan, CorruptCrcOfTheLastRecordIsATornTail) {
  const auto payloads = sample_payloads();
  const std::string full = journal_of(payloads);
  const std::string before_last =
      journal_of(std::vector<std::string>(payloads.begin(), payloads.end() - 1));
  // Flip each byte of the last record's CRC and payload in turn.
  for (std::size_t k = before_last.size() + 4; k < full.size(); ++k) {
    std::string bytes = full;
    bytes[k] = static_cast<char>(bytes[k] ^ 0x5A);
    const JournalScan scan = scan_journal(bytes, "j");
    EXPECT_TRUE(scan.torn) << k;
    EXPECT_EQ(scan.payloads.size(), payloads.size() - 1) << k;
    EXPECT_NE(scan.warning.find("CRC mismatch"), std::string::npos) << scan.warning;
  }
}

TEST(JournalScan, CorruptionBeforeTheEndIsAnError) {
  const auto payloads = sample_payloads();
  const std::string full = journal_of(payloads);
  const std::size_t second = kJournalHeaderSize + kRecordHeaderSize + payloads[0].size();
  std::string bytes = full;
  bytes[second + kRecordHeaderSize + 5] ^= 1;  // in the second record's payload
  try {
    scan_journal(bytes, "j");
    FAIL() << "no error";
  } catch (const JournalError& e) {
    EXPECT_EQ(std::string(e.what()),
              "journal j: record 2 at offset " + std::to_string(second) +
                  ": CRC mismatch, followed by more data: corrupt journal (not a torn tail; "
                  "nothing was truncated)");
  }
  // A corrupt length that points inside the file.
  bytes = full;
  bytes[second] = 0;
  bytes[second + 1] = 0;
  bytes[second + 2] = 0;
  bytes[second + 3] = 0;
  EXPECT_THROW(scan_journal(bytes, "j"), JournalError);
}

TEST(JournalScan, ZeroFilledTailIsTorn) {
  // A file system may leave zeros where an unsynced append was going.
  const auto payloads = sample_payloads();
  const std::string bytes = journal_of(payloads) + std::string(4096, '\0');
  const JournalScan scan = scan_journal(bytes, "j");
  EXPECT_TRUE(scan.torn);
  EXPECT_EQ(scan.payloads, payloads);
  EXPECT_NE(scan.warning.find("record length 0 out of range"), std::string::npos);
}

TEST(Journal, AppendReopenAndTruncateTornTail) {
  const std::string dir = temp_dir("cycle");
  const auto payloads = sample_payloads();
  {
    Journal j(dir);  // creates the directory and the file
    EXPECT_TRUE(j.recovered().empty());
    EXPECT_TRUE(j.warning().empty());
    j.append({payloads[0], payloads[1]});
    j.sync();
    j.append({payloads[2]});
    j.sync();
    EXPECT_EQ(j.records(), 3);
  }
  const std::string path = dir + "/measurements.journal";
  const std::string good = read_file(path);
  EXPECT_EQ(good, journal_of({payloads[0], payloads[1], payloads[2]}));
  // Simulate a crash half way through writing the fourth record.
  const std::string fourth = encode_record(payloads[3].data(), payloads[3].size());
  write_file(path, good + fourth.substr(0, 6));
  {
    Journal j(dir);
    EXPECT_EQ(j.recovered(), std::vector<std::string>(payloads.begin(), payloads.begin() + 3));
    EXPECT_NE(j.warning().find("torn tail of 6 bytes truncated"), std::string::npos)
        << j.warning();
    EXPECT_EQ(read_file(path), good);  // truncated on open
    j.append({payloads[3]});
    j.sync();
  }
  {
    Journal j(dir);
    EXPECT_EQ(j.recovered(), payloads);
    EXPECT_TRUE(j.warning().empty());
  }
  std::filesystem::remove_all(dir);
}

TEST(Journal, EmptyOrTornHeaderFileStartsFresh) {
  const std::string dir = temp_dir("header");
  { Journal j(dir); }
  const std::string path = dir + "/measurements.journal";
  EXPECT_EQ(read_file(path), header());
  write_file(path, header().substr(0, 3));
  {
    Journal j(dir);
    EXPECT_NE(j.warning().find("torn header"), std::string::npos);
    j.append({"x"});
  }
  EXPECT_EQ(read_file(path), journal_of({"x"}));
  write_file(path, "garbage!garbage!");
  EXPECT_THROW(Journal{dir}, JournalError);
  EXPECT_EQ(read_file(path), "garbage!garbage!");  // left alone
  std::filesystem::remove_all(dir);
}

TEST(Journal, OneWriterAtATime) {
  const std::string dir = temp_dir("lock");
  {
    Journal first(dir);
    try {
      Journal second(dir);
      FAIL() << "second writer not refused";
    } catch (const JournalError& e) {
      EXPECT_EQ(std::string(e.what()),
                "journal " + dir + "/measurements.journal: in use by another process (locked)");
    }
  }
  Journal again(dir);  // released with the first
  std::filesystem::remove_all(dir);
}

TEST(Journal, NotADirectory) {
  const std::string dir = temp_dir("file");
  write_file(dir, "a file");
  try {
    Journal j(dir);
    FAIL() << "no error";
  } catch (const JournalError& e) {
    EXPECT_EQ(std::string(e.what()), "journal directory " + dir + ": not a directory");
  }
  std::remove(dir.c_str());
}

}  // namespace
}  // namespace cplslam::daemon
