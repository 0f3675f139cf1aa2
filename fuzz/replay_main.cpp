// The driver for fuzz targets in the normal (non-libFuzzer) build: runs files through the target's
// run_one (fuzz_target.h) once each, so that the corpus is a regression suite.
//   fuzz_<name> --expect LIST TARGET CORPUS_DIR   every seed in CORPUS_DIR (recursively) must get
//                                                 the verdict LIST gives it: refused when LIST
//                                                 names it as "TARGET/<path in the folder>",
//                                                 decoded otherwise; every LIST entry of TARGET
//                                                 must exist. Exit 1 on any mismatch.
//   fuzz_<name> PATH...                           each file (or every file in each folder): its
//                                                 verdict, printed; exit 0 when there was a file.
// LIST is fuzz/corpus/invalid.txt (format in fuzz/README.md). A crash is a failure either way.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_target.h"

namespace fs = std::filesystem;

namespace {

avateer::Status run_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return avateer::fuzz::run_one(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()));
}

std::vector<fs::path> files_under(const fs::path& arg) {
  std::vector<fs::path> out;
  if (!fs::is_directory(arg)) return {arg};
  for (const auto& e : fs::recursive_directory_iterator(arg)) {
    if (e.is_regular_file()) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// "<target>/<path>" -> reason, for the entries of `target` in the list (# comments, blank lines).
std::map<std::string, std::string> invalid_seeds(const fs::path& list, const std::string& target, bool& ok) {
  std::map<std::string, std::string> out;
  std::ifstream in(list);
  if (!in) {
    std::printf("%s: cannot read the list of invalid seeds\n", list.c_str());
    ok = false;
  }
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string path, reason;
    if (!(words >> path)) continue;
    std::getline(words >> std::ws, reason);
    if (reason.empty()) {
      std::printf("%s:%d: an entry is \"<target>/<file> <why it is invalid>\"\n", list.c_str(), n);
      ok = false;
    }
    if (path.starts_with(target + "/")) out[path.substr(target.size() + 1)] = reason;
  }
  return out;
}

int check_corpus(const fs::path& list, const std::string& target, const fs::path& corpus) {
  bool ok = true;
  std::map<std::string, std::string> invalid = invalid_seeds(list, target, ok);
  int valid = 0, refused = 0;
  for (const fs::path& p : files_under(corpus)) {
    const std::string name = p.lexically_relative(corpus).generic_string();
    const avateer::Status s = run_file(p);
    const auto listed = invalid.find(name);
    if (listed == invalid.end()) {
      ++valid;
      if (!s) {
        std::printf("FAIL %s/%s: meant to be valid (not in %s), but the reader refuses it: %s\n", target.c_str(), name.c_str(), list.c_str(),
                    s.error().message().c_str());
        ok = false;
      }
      continue;
    }
    ++refused;
    if (s) {
      std::printf("FAIL %s/%s: listed as invalid in %s (%s), but the reader accepts it\n", target.c_str(), name.c_str(), list.c_str(),
                  listed->second.c_str());
      ok = false;
    } else {
      std::printf("refused as meant: %s/%s: %s\n", target.c_str(), name.c_str(), s.error().message().c_str());
    }
    invalid.erase(listed);
  }
  for (const auto& [name, reason] : invalid) {
    std::printf("FAIL %s/%s: listed in %s, but there is no such seed in %s\n", target.c_str(), name.c_str(), list.c_str(), corpus.c_str());
    ok = false;
  }
  std::printf("%s: %d seeds decode, %d are refused as meant\n", target.c_str(), valid, refused);
  if (valid + refused == 0) {
    std::printf("FAIL %s: no seed in %s\n", target.c_str(), corpus.c_str());
    ok = false;
  }
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--expect") return check_corpus(argv[2], argv[3], argv[4]);
  int files = 0;
  for (int i = 1; i < argc; ++i) {
    for (const fs::path& p : files_under(argv[i])) {
      const avateer::Status s = run_file(p);
      std::printf("%s: %s\n", p.c_str(), s ? "decodes" : ("refused: " + s.error().message()).c_str());
      ++files;
    }
  }
  std::printf("replayed %d inputs\n", files);
  return files > 0 ? 0 : 1;
}
