#pragma once
// kerf's exit codes (README, "Commands"), shared by the commands (app/) and by `kerf
// sweep`'s case runner (study/), which reads them back from the cases it runs.

namespace kerf::platform {

/// 0 done, 1 the run failed, 2 bad input, 130 interrupted after saving a checkpoint.
enum ExitCode : int { kOk = 0, kFailed = 1, kBadInput = 2, kInterrupted = 130 };

}  // namespace kerf::platform
