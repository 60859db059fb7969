// ogskel: command-line front end of the Octree-graph curve skeletonizer.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "huge_page_heap.h"
#ifdef OGSKEL_REMOTE_BY_EXEC
#include "remote_exec.h"
#endif

namespace ogskel::cli {

#ifdef OGSKEL_REMOTE_BY_EXEC
// In `ogskel`, the remote commands run in ogskel-remote (remote_exec.h).
int RunHealth(const std::vector<std::string>&) { return RunInRemoteBinary(); }
int RunServerInfo(const std::vector<std::string>&) { return RunInRemoteBinary(); }
#endif

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"skeletonize", "compute the curve skeleton of point-cloud files", SkeletonizeHelp(),
       RunSkeletonize},
      {"render", "draw a cloud (and its skeleton) as a PNG picture", kRenderHelp, RunRender},
      {"info", "show the format, size and bounds of a point-cloud file", kInfoHelp, RunInfo},
      {"generate", "write a synthetic scan with a known skeleton", kGenerateHelp, RunGenerate},
#if defined(OGSKEL_WITH_SERVICE) || defined(OGSKEL_REMOTE_BY_EXEC)
      {"health", "check that an ogskel service is serving", kHealthHelp, RunHealth},
      {"server-info", "show the version, limits and load of an ogskel service", kServerInfoHelp,
       RunServerInfo},
#endif
  };
  return commands;
}

namespace {

void PrintUsage(std::FILE* out) {
  std::fputs(
      "Usage: ogskel COMMAND [ARGS...]\n"
      "\n"
      "Curve skeletons of point clouds with the Octree-graph method (Cao & Xu 2015).\n"
      "\n"
      "Commands:\n",
      out);
  for (const Command& c : Commands()) std::fprintf(out, "  %-12s %s\n", c.name, c.summary);
  std::fputs(
      "\n"
      "Options:\n"
      "  -h, --help     show this help ('ogskel help COMMAND' or 'ogskel COMMAND --help'\n"
      "                 for a command)\n"
      "  --version      show the version\n"
      "\n"
      "Example:\n"
      "  ogskel generate tree -o tree.ply --one-sided --noise 0.01\n"
      "  ogskel skeletonize tree.ply              # writes tree.skeleton.json\n"
      "  ogskel render tree.ply tree.skeleton.json -o tree.png\n",
      out);
}

const Command* Find(const std::string& name) {
  for (const Command& c : Commands())
    if (name == c.name) return &c;
  return nullptr;
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return kExitUsage;
  }
  const std::string first = argv[1];
  if (first == "-h" || first == "--help") {
    PrintUsage(stdout);
    return kExitOk;
  }
  if (first == "--version") {
    std::printf("ogskel %s\n", OGSKEL_VERSION);
    return kExitOk;
  }
  if (first == "help") {
    if (argc == 2) {
      PrintUsage(stdout);
      return kExitOk;
    }
    const Command* c = Find(argv[2]);
    if (c == nullptr) return UsageError("", "unknown command '" + std::string(argv[2]) + "'");
    if (argc > 3) return UsageError("", "help takes one COMMAND");
    std::fputs(c->help, stdout);
    return kExitOk;
  }
  if (!first.empty() && first[0] == '-') return UsageError("", "unknown option '" + first + "'");
  const Command* c = Find(first);
  if (c == nullptr) return UsageError("", "unknown command '" + first + "'");
  return c->run(std::vector<std::string>(argv + 2, argv + argc));
}

}  // namespace
}  // namespace ogskel::cli

int main(int argc, char** argv) {
  // First, while the heap is small and no other thread runs.
  ogskel::cli::ReserveHugePageHeap();
#ifdef OGSKEL_REMOTE_BY_EXEC
  ogskel::cli::RememberCommandLine(argc, argv);
#endif
  // A write beyond RLIMIT_FSIZE then fails with EFBIG, and the atomic writer
  // removes its temporary file, instead of the process being killed with it
  // left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  return ogskel::cli::Main(argc, argv);
}
