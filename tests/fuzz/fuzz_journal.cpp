// libFuzzer target: any bytes as a journal file. scan_journal must return
// the good records (re-encoding them must give back exactly the good prefix)
// or throw JournalError; never crash.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "daemon/journal.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cplslam::daemon;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const JournalScan scan = scan_journal(bytes, "fuzz");
    if (scan.good_size > bytes.size()) std::abort();
    if (scan.torn == scan.warning.empty()) std::abort();
    if (scan.good_size >= kJournalHeaderSize) {
      std::string again(kJournalMagic, kJournalHeaderSize);
      for (const std::string& p : scan.payloads) again += encode_record(p.data(), p.size());
      if (again != bytes.substr(0, scan.good_size)) std::abort();
    } else if (!scan.payloads.empty()) {
      std::abort();
    }
  } catch (const JournalError&) {
  }
  return 0;
}
