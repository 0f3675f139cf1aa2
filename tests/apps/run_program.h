// Runs a program as a user would (no shell) and captures what it did: exit status or signal,
// stdout and stderr.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace avateer::testing {

struct ProgramRun {
  bool started = false;  // false when the program could not be spawned
  bool exited = false;   // true when it ended by exit(), false when a signal ended it
  int status = -1;       // exit status when exited
  int signal = 0;        // the signal that ended it when !exited
  std::string out, err;  // everything it wrote to stdout and stderr
};

// Runs `program` with `args` (argv[1..]) and waits for it. stdin is /dev/null; stdout and
// stderr go to files in `scratch`, read back when it ends.
ProgramRun run_program(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& scratch);

// The same, in two halves, for tests that act while the program runs (e.g. kill it by its pid).
struct SpawnedProgram {
  int pid = -1;                    // > 0 when it started
  std::filesystem::path out, err;  // where its stdout and stderr go
};
SpawnedProgram spawn_program(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& scratch);
ProgramRun wait_program(const SpawnedProgram& p);  // waits for it to end (however it ends)

// "exited with 0", "exited with 1", "killed by signal 11": for assertion messages.
std::string describe(const ProgramRun& run);

}  // namespace avateer::testing
