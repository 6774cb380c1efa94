// Journal::compact: the rewritten journal reopens with exactly the compacted
// set (plus what was appended after it), stays locked, and a crash at any step
// (a leftover temp file, torn or complete) leaves the old journal intact.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "daemon/journal.h"

namespace cplslam::daemon {
namespace {

std::string temp_dir(const std::string& name) {
  const char* base = std::getenv("TMPDIR");
  std::string dir = std::string(base ? base : "/tmp") + "/cplslam_compaction_test_" +
                    std::to_string(::getpid()) + "_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

std::string journal_path(const std::string& dir) { return dir + "/" + kJournalFileName; }
std::string temp_path(const std::string& dir) { return dir + "/" + kCompactionTempName; }

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string journal_of(const std::vector<std::string>& payloads) {
  std::string bytes(kJournalMagic, kJournalHeaderSize);
  for (const std::string& p : payloads) bytes += encode_record(p.data(), p.size());
  return bytes;
}

const std::vector<std::string> kOld = {"a", "b-duplicate", "b-duplicate", "c", "d-invalid"};
const std::vector<std::string> kKept = {"a", "b-duplicate", "c"};

TEST(JournalCompaction, ReopenGivesExactlyTheCompactedSetThenAppends) {
  const std::string dir = temp_dir("reopen");
  {
    Journal j(dir);
    j.append(kOld);
    j.sync();
  }
  {
    Journal j(dir);
    ASSERT_EQ(j.recovered(), kOld);
    j.compact(kKept);
    EXPECT_EQ(j.records(), 3);
    EXPECT_FALSE(std::filesystem::exists(temp_path(dir)));
    j.append({"e"});  // appends go to the new file
    j.sync();
  }
  Journal j(dir);
  EXPECT_EQ(j.recovered(), (std::vector<std::string>{"a", "b-duplicate", "c", "e"}));
  EXPECT_TRUE(j.warning().empty());
  EXPECT_TRUE(j.leftover_note().empty());
  std::filesystem::remove_all(dir);
}

TEST(JournalCompaction, CompactingToTheSameSetIsIdentity) {
  const std::string dir = temp_dir("identity");
  { Journal(dir).append(kKept); }
  {
    Journal j(dir);
    j.compact(j.recovered());
  }
  std::ifstream in(journal_path(dir), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, journal_of(kKept));
  std::filesystem::remove_all(dir);
}

TEST(JournalCompaction, TheNewJournalIsStillLocked) {
  const std::string dir = temp_dir("locked");
  Journal j(dir);
  j.append(kOld);
  j.compact(kKept);
  EXPECT_THROW(Journal second(dir), JournalError);  // the lock moved with the name
  std::filesystem::remove_all(dir);
}

// A crash before the rename leaves the temp file: torn (crash while writing
// it) or complete (crash just before rename). Either way the journal under its
// name is the old one, whole, and the leftover is removed on open.
TEST(JournalCompaction, CrashBeforeRenameKeepsTheOldJournal) {
  const std::string complete = journal_of(kKept);
  for (const std::string& leftover :
       {complete.substr(0, complete.size() - 3), complete, std::string()}) {
    const std::string dir = temp_dir("crash_before_rename");
    { Journal(dir).append(kOld); }
    write_file(temp_path(dir), leftover);
    {
      Journal j(dir);
      EXPECT_EQ(j.recovered(), kOld) << "leftover of " << leftover.size() << " bytes";
      EXPECT_NE(j.leftover_note().find("interrupted compaction"), std::string::npos);
      EXPECT_FALSE(std::filesystem::exists(temp_path(dir)));
      // And compaction works again afterwards.
      j.compact(kKept);
    }
    EXPECT_EQ(Journal(dir).recovered(), kKept);
    std::filesystem::remove_all(dir);
  }
}

// A crash after the rename: the new journal is whole under the journal's name
// (it was fsynced before the rename), whether or not the directory was synced.
TEST(JournalCompaction, CrashAfterRenameGivesTheNewJournal) {
  const std::string dir = temp_dir("crash_after_rename");
  { Journal(dir).append(kOld); }
  // The state the rename leaves: the compacted file under the journal's name.
  write_file(journal_path(dir), journal_of(kKept));
  Journal j(dir);
  EXPECT_EQ(j.recovered(), kKept);
  EXPECT_TRUE(j.warning().empty());
  std::filesystem::remove_all(dir);
}

TEST(JournalCompaction, FailureLeavesTheOldJournalInUse) {
  const std::string dir = temp_dir("failure");
  {
    Journal j(dir);
    j.append(kOld);
    // The temp file's name is taken by a directory: the temp cannot be created.
    ASSERT_EQ(::mkdir(temp_path(dir).c_str(), 0777), 0);
    try {
      j.compact(kKept);
      FAIL() << "compact() should have thrown";
    } catch (const JournalError& e) {
      EXPECT_NE(std::string(e.what()).find("unchanged"), std::string::npos) << e.what();
    }
    j.append({"e"});
    j.sync();
  }
  std::filesystem::remove(temp_path(dir));
  std::vector<std::string> want = kOld;
  want.push_back("e");
  EXPECT_EQ(Journal(dir).recovered(), want);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cplslam::daemon
