#pragma once
// Which build made a result: the version, the git commit (with -dirty when the checkout had
// uncommitted changes), the compiler and its flags. `intrude --version` prints it, and
// run.json, bed.json and summary.json record the version and commit, so that a user can tell
// whether two result folders are comparable. Defined in a file the build writes (CMakeLists.txt).
namespace intrude {

struct BuildInfo {
  const char* version;
  const char* commit;
  const char* compiler;
  const char* flags;
};

const BuildInfo& build_info();

}  // namespace intrude
