// Independent tasks on a few threads: the worker loop that the DEM probe campaign
// (dem/campaign.cpp) and the law fits of `soilprobe calibrate` share.
//
// Each thread takes the next task index until none is left, so long and short tasks balance
// themselves. Tasks must not share mutable state without their own locking; which thread
// runs which task is not deterministic, so results belong in per-task slots.
#pragma once

#include <cstddef>
#include <functional>

namespace soilprobe {

/// Calls task(k) for k = 0 .. count - 1 on min(threads, count) threads, the calling thread
/// one of them (threads <= 1: all on the calling thread, in order). After a task throws, no
/// further task starts; once every thread has stopped, the first exception is rethrown. A
/// caller that wants every task to run whatever happens catches inside its task.
void run_in_parallel(std::size_t count, int threads, const std::function<void(std::size_t)>& task);

}  // namespace soilprobe
