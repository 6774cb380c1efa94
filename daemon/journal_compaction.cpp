// Journal::compact: write the new record set to a temp file, make it durable,
// rename it over the journal, make the rename durable (see journal.h).
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

#include "daemon/journal.h"
#include "daemon/journal_file.h"

namespace cplslam::daemon {

void Journal::compact(const std::vector<std::string>& payloads) {
  using journal_file::errno_text;
  const std::string temp = dir_ + "/" + kCompactionTempName;
  std::string data(kJournalMagic, kJournalHeaderSize);
  std::size_t total = data.size();
  for (const std::string& p : payloads) total += kRecordHeaderSize + p.size();
  data.reserve(total);
  for (const std::string& p : payloads) data += encode_record(p.data(), p.size());

  const int fd = ::open(temp.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    throw JournalError("journal " + temp + ": cannot create: " + errno_text() + "; " + path_ +
                       " unchanged");
  }
  auto fail = [&](const std::string& what) {
    const std::string message = "journal " + temp + ": " + what + "; " + path_ + " unchanged";
    ::close(fd);
    ::unlink(temp.c_str());
    throw JournalError(message);
  };
  // Locked before it gets the journal's name, so the name never points to an
  // unlocked journal (a second daemon is refused throughout).
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) fail("cannot lock: " + errno_text());
  try {
    journal_file::write_all(fd, data, temp);
  } catch (const JournalError& e) {
    fail(e.what());
  }
  if (::fsync(fd) != 0) fail("fsync failed: " + errno_text());
  if (::rename(temp.c_str(), path_.c_str()) != 0) fail("cannot rename over the journal: " + errno_text());
  // The new journal is in place: from here on it is the one in use.
  ::close(fd_);
  fd_ = fd;
  records_ = static_cast<std::int64_t>(payloads.size());
  if (::lseek(fd_, 0, SEEK_END) < 0) {
    throw JournalError("journal " + path_ + ": seek failed: " + errno_text());
  }
  if (!journal_file::sync_dir(dir_)) {
    throw JournalError("journal directory " + dir_ + ": fsync after compaction failed: " +
                       errno_text());
  }
}

}  // namespace cplslam::daemon
