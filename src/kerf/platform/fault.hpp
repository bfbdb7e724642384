#pragma once
// Fault injection for the crash tests (tests/process/test_fault_injection.cpp): kerf kills
// itself with SIGKILL at a chosen file event, so a test can interrupt a run at every state
// its files pass through, deterministically, on any machine load. Off unless the
// environment asks for it:
//   KERF_FAULT_KILL_AT=N   the N-th file event of this process (1 = the first);
//   KERF_FAULT_KILL_ON=P   the first file event on a file whose name starts with P;
//   KERF_FAULT_TRACE=F     append each event's file name to F, one per line.
// File events: a CSV created, a CSV row written, an atomic file's temporary written and
// synced (before its rename), and the rename done. Between two events kerf changes no file,
// so a kill at any other moment leaves what a kill at the event before it leaves.
#include <filesystem>

namespace kerf::platform {

/// One file event on `file` (see above); returns unless this is the event to kill at.
void faultPoint(const std::filesystem::path& file);

}  // namespace kerf::platform
