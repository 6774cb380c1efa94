// POSIX file helpers shared by the journal (journal.cpp) and its compaction
// (journal_compaction.cpp).
#pragma once

#include <string>

namespace cplslam::daemon::journal_file {

// strerror(errno).
std::string errno_text();
// Writes all of `data` (retrying on EINTR and short writes); throws
// JournalError naming `path` on failure.
void write_all(int fd, const std::string& data, const std::string& path);
// fsync(2) of a directory, so that entries created or renamed in it are
// durable. False if the directory cannot be opened or synced.
bool sync_dir(const std::string& dir);

}  // namespace cplslam::daemon::journal_file
