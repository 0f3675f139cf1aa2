#include "run_program.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <fstream>
#include <sstream>

extern char** environ;

namespace avateer::testing {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

SpawnedProgram spawn_program(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& scratch) {
  SpawnedProgram p;
  p.out = scratch / "stdout.txt";
  p.err = scratch / "stderr.txt";
  std::vector<std::string> all = {program};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);

  const std::string out = p.out.string(), err = p.err.string();
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int spawned = ::posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (spawned == 0) p.pid = pid;
  return p;
}

ProgramRun wait_program(const SpawnedProgram& p) {
  ProgramRun run;
  if (p.pid <= 0) return run;
  run.started = true;
  int status = 0;
  while (::waitpid(p.pid, &status, 0) < 0 && errno == EINTR) {
  }
  run.exited = WIFEXITED(status);
  if (run.exited) run.status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) run.signal = WTERMSIG(status);
  run.out = slurp(p.out);
  run.err = slurp(p.err);
  return run;
}

ProgramRun run_program(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& scratch) {
  return wait_program(spawn_program(program, args, scratch));
}

std::string describe(const ProgramRun& run) {
  if (!run.started) return "could not be started";
  if (!run.exited) return "killed by signal " + std::to_string(run.signal);
  return "exited with " + std::to_string(run.status);
}

}  // namespace avateer::testing
