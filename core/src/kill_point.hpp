// Fault injection for the crash-safety tests of checkpoints (tests/cli/checkpoint_kill.py):
// with DENER_TEST_KILL_AT="<point>:<n>" in the environment, the n-th time (from 1) the process
// reaches kill_point("<point>") it kills itself with SIGKILL, as a kill -9 or a power cut would
// at exactly that moment. Without the variable a kill point costs one branch. The points are
// named where they are placed (storage_log.cpp, checkpoint.cpp).
#pragma once

namespace dener::core {

void kill_point(const char* name);

}  // namespace dener::core
